//! Fuzz-style: thousands of seeded random corruptions of a valid 7-link arm.
//! Loading must always give a model or an error, never a panic; a model that
//! loads must also survive FK and Jacobians of every frame.

use opspace::io::{load_urdf_str, UrdfOptions};
use opspace::kinematics::{self, Expressed};
use opspace::rng::Rng;
use opspace::Data;
use std::panic::{catch_unwind, AssertUnwindSafe};

fn arm() -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"arm7\">\n  <material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/></material>\n");
    s += "  <link name=\"base\"><visual><geometry><box size=\"0.2 0.2 0.1\"/></geometry><material name=\"grey\"/></visual></link>\n";
    let types = ["revolute", "revolute", "continuous", "revolute", "prismatic", "revolute", "revolute"];
    let axes = ["0 0 1", "0 1 0", "0 0 1", "0 -1 0", "1 0 0", "0 0.6 0.8", "0 0 1"];
    for i in 1..=7 {
        s += &format!(
            "  <link name=\"link{i}\">\n    <inertial>\n      <origin xyz=\"0.01 -0.02 0.1{i}\" rpy=\"0.1 0.2 0.{i}\"/>\n      <mass value=\"{m}\"/>\n      <inertia ixx=\"0.0{i}\" ixy=\"0.001\" ixz=\"0\" iyy=\"0.0{i}\" iyz=\"-0.002\" izz=\"0.01\"/>\n    </inertial>\n    <visual><origin xyz=\"0 0 0.1\"/><geometry><mesh filename=\"package://arm7/meshes/link{i}.stl\" scale=\"0.001 0.001 0.001\"/></geometry></visual>\n    <collision><geometry><cylinder radius=\"0.05\" length=\"0.2\"/></geometry></collision>\n  </link>\n",
            m = 3.0 - 0.3 * i as f64
        );
        s += &format!(
            "  <joint name=\"joint{i}\" type=\"{t}\">\n    <parent link=\"{p}\"/>\n    <child link=\"link{i}\"/>\n    <origin xyz=\"0 0.0{i} 0.2\" rpy=\"0 {r} 0\"/>\n    <axis xyz=\"{a}\"/>\n    <limit lower=\"-2.{i}\" upper=\"2.{i}\" effort=\"{e}\" velocity=\"2.5\"/>\n  </joint>\n",
            t = types[i - 1],
            p = if i == 1 { "base".to_string() } else { format!("link{}", i - 1) },
            r = if i % 2 == 0 { "1.5707963" } else { "0" },
            a = axes[i - 1],
            e = 80 - 10 * i
        );
    }
    s += "  <link name=\"tool\"/>\n  <joint name=\"tool_joint\" type=\"fixed\"><parent link=\"link7\"/><child link=\"tool\"/><origin xyz=\"0 0 0.1\"/></joint>\n";
    s += "  <transmission name=\"t1\"><type>SimpleTransmission</type><joint name=\"joint1\"/></transmission>\n";
    s += "  <gazebo reference=\"link1\"><material>Gazebo/Grey</material></gazebo>\n</robot>\n";
    s
}

const JUNK: &[char] = &['<', '>', '/', '"', '=', ' ', '\n', '0', '1', '-', '.', 'e', 'x', '&', ';', '!', '?', 'é', '\u{0}'];
const NUMBERS: &[&str] = &["nan", "NaN", "-1", "1e400", "-1e400", "inf", "", "1e-400", "abc", "1e300", "0", "-0", "1 2", "0x10", "1,5"];
const NAMES: &[&str] = &["base", "link3", "tool", "joint2", "", "nowhere", "link7"];
const TYPES: &[&str] = &["hinge", "planar", "fixed", "floating", "continuous", "prismatic", ""];

/// Positions where a token made of `pred` characters starts, and its end.
fn tokens(s: &[char], pred: impl Fn(char) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        if pred(s[i]) {
            let start = i;
            while i < s.len() && pred(s[i]) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn splice(s: &mut Vec<char>, range: (usize, usize), with: &str) {
    s.splice(range.0..range.1, with.chars());
}

fn corrupt(text: &str, rng: &mut Rng) -> String {
    let mut s: Vec<char> = text.chars().collect();
    let n_edits = 1 + rng.below(4);
    for _ in 0..n_edits {
        if s.is_empty() {
            break;
        }
        let len = s.len();
        match rng.below(12) {
            0 => {
                s.remove(rng.below(len));
            }
            1 => {
                let i = rng.below(len);
                let c = s[i];
                s.insert(i, c);
            }
            2 if len > 1 => {
                let i = rng.below(len - 1);
                s.swap(i, i + 1);
            }
            3 => {
                let c = JUNK[rng.below(JUNK.len())];
                s.insert(rng.below(len + 1), c);
            }
            4 => s.truncate(rng.below(len)),
            5 | 6 => {
                // a number
                let t = tokens(&s, |c| c.is_ascii_digit() || c == '.' || c == '-');
                if !t.is_empty() {
                    let r = t[rng.below(t.len())];
                    splice(&mut s, r, NUMBERS[rng.below(NUMBERS.len())]);
                }
            }
            7 => {
                // an attribute: ` key="value"`
                let t: Vec<(usize, usize)> = tokens(&s, |c| c.is_ascii_alphabetic() || c == '_')
                    .into_iter()
                    .filter(|&(_, e)| e + 1 < s.len() && s[e] == '=' && s[e + 1] == '"')
                    .collect();
                if !t.is_empty() {
                    let (b, e) = t[rng.below(t.len())];
                    let close = (e + 2..s.len()).find(|&k| s[k] == '"').map_or(s.len(), |k| k + 1);
                    s.drain(b..close);
                }
            }
            8 => {
                // an element: from a '<' to its matching '>' (self-closing or an opening tag)
                let opens: Vec<usize> = (0..len).filter(|&k| s[k] == '<').collect();
                let b = opens[rng.below(opens.len())];
                if let Some(e) = (b..len).find(|&k| s[k] == '>') {
                    s.drain(b..=e);
                }
            }
            9 => {
                // a whole line, or a duplicated one
                let text: String = s.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                let k = rng.below(lines.len());
                if rng.below(2) == 0 {
                    lines.remove(k);
                } else {
                    lines.insert(k, lines[k]);
                }
                s = lines.join("\n").chars().collect();
            }
            10 => {
                // a name reference
                let t: Vec<(usize, usize)> = tokens(&s, |c| c.is_ascii_alphanumeric() || c == '_')
                    .into_iter()
                    .filter(|&(b, _)| s[..b].ends_with(&['l', 'i', 'n', 'k', '=', '"']) || s[..b].ends_with(&['n', 'a', 'm', 'e', '=', '"']))
                    .collect();
                if !t.is_empty() {
                    let r = t[rng.below(t.len())];
                    splice(&mut s, r, NAMES[rng.below(NAMES.len())]);
                }
            }
            _ => {
                // a joint type
                let t: Vec<(usize, usize)> = tokens(&s, |c| c.is_ascii_alphabetic())
                    .into_iter()
                    .filter(|&(b, _)| s[..b].ends_with(&['t', 'y', 'p', 'e', '=', '"']))
                    .collect();
                if !t.is_empty() {
                    let r = t[rng.below(t.len())];
                    splice(&mut s, r, TYPES[rng.below(TYPES.len())]);
                }
            }
        }
    }
    s.into_iter().collect()
}

/// Loads, and if that succeeds runs FK and every frame's Jacobian; Ok(true) if a model came out.
fn exercise(xml: &str, floating: bool) -> bool {
    let opts = UrdfOptions { floating_base: floating, ..Default::default() };
    match load_urdf_str(xml, &opts) {
        Ok(m) => {
            let mut d = Data::new(&m);
            let q = m.random_configuration(1);
            kinematics::forward_kinematics(&m, &mut d, &q).unwrap();
            let mut j = nalgebra::DMatrix::zeros(6, m.nv);
            for f in 0..m.frames.len() {
                kinematics::frame_jacobian(&m, &d, f, &nalgebra::Vector3::zeros(), Expressed::World, &mut j).unwrap();
            }
            true
        }
        Err(e) => {
            let _ = e.to_string();
            false
        }
    }
}

#[test]
fn corrupted_urdf_never_panics() {
    let base = arm();
    assert!(exercise(&base, false), "the uncorrupted arm must load");
    let m = load_urdf_str(&base, &UrdfOptions::default()).unwrap();
    assert_eq!((m.nq, m.nv, m.frames.len()), (7, 7, 17));
    let (mut ok, mut err) = (0usize, 0usize);
    let cases = 6000;
    for seed in 0..cases {
        let mut rng = Rng::new(seed);
        let xml = corrupt(&base, &mut rng);
        let floating = seed % 5 == 0;
        match catch_unwind(AssertUnwindSafe(|| exercise(&xml, floating))) {
            Ok(true) => ok += 1,
            Ok(false) => err += 1,
            Err(_) => panic!("seed {seed}: the loader panicked on\n{xml}"),
        }
    }
    // both outcomes occur: the corruptions are neither all harmless nor all fatal
    assert!(ok > cases as usize / 20 && err > cases as usize / 5, "{ok} models, {err} errors");
    println!("{ok} models, {err} errors out of {cases}");
}
