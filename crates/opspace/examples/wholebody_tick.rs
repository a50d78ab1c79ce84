//! Profiling driver of the whole-body tick on the Talos standing-and-reaching task of
//! benchmarks/wholebody_peers, over states recorded there by record_states.py (see it):
//! `cargo run --release --example wholebody_tick -- DIR [reps]` prints the time per tick
//! (a wall-clock time on a shared machine: for comparisons use callgrind's counts, or the
//! peers' driver for ratios).
use opspace::control::orientation::OrientationError;
use opspace::control::trajectory::ConstantOrientation;
use opspace::control::{ComTask, Contact, ContactKind, Controller, FrameTask, Law, Posture, WholeBodyController, WholeBodyTask};
use opspace::io::{load_urdf_file, UrdfOptions};
use opspace::spatial::{Mat3, Vec3};

fn rows(path: &str) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect()).collect()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let dir = &a[1];
    let reps: usize = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(20);
    let m = load_urdf_file(format!("{dir}/talos.urdf"), &UrdfOptions { floating_base: true, ..Default::default() }).unwrap();
    let s = rows(&format!("{dir}/setup.txt"));
    let states = rows(&format!("{dir}/states.txt"));
    let (q0, h0, c0) = (&s[0], &s[1], &s[2]);
    let rot = |r: &Vec<f64>| Mat3::from_row_slice(r);
    let cs: Vec<Contact> = ["left_sole_link", "right_sole_link"]
        .iter()
        .map(|f| Contact::new(&m, f, ContactKind::Surface { size: Some((0.105, 0.065)) }, 0.7, None).unwrap())
        .collect();
    let com = ComTask::new(&m, &[0, 1, 2]).unwrap().with_goal(c0).unwrap().with_gains(30.0, 11.0).unwrap();
    let hand = FrameTask::position(&m, "gripper_right_base_link", Vec3::zeros()).unwrap().with_goal(h0).unwrap().with_gains(100.0, 20.0).unwrap().with_law(Law::Tracking).unwrap();
    let torso = FrameTask::orientation(&m, "torso_2_link", OrientationError::Quaternion).unwrap().with_orientation_target(Box::new(ConstantOrientation(rot(&s[3])))).with_gains(100.0, 20.0).unwrap();
    let hrot = FrameTask::orientation(&m, "gripper_right_base_link", OrientationError::Quaternion).unwrap().with_orientation_target(Box::new(ConstantOrientation(rot(&s[4])))).with_gains(100.0, 20.0).unwrap();
    let mut c = WholeBodyController::new(m.clone(), cs)
        .unwrap()
        .with_task(WholeBodyTask::Com(com))
        .unwrap()
        .with_task(WholeBodyTask::Frame(hand))
        .unwrap()
        .with_task(WholeBodyTask::Frame(torso))
        .unwrap()
        .with_task(WholeBodyTask::Frame(hrot))
        .unwrap()
        .with_posture(Posture::new(q0, 50.0, 14.0).unwrap())
        .unwrap();
    let (nq, nv) = (m.nq, m.nv);
    let mut tau = vec![0.0; nv];
    let mut check = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..reps {
        for st in &states {
            c.torque(st[0], &st[1..1 + nq], &st[1 + nq..1 + nq + nv], &mut tau).unwrap();
            check += tau.iter().map(|x| x.abs()).sum::<f64>();
        }
    }
    let n = reps * states.len();
    println!("nv {nv}: {n} ticks, {:.2} us/tick, checksum {check:.9e}", t0.elapsed().as_secs_f64() * 1e6 / n as f64);
}
