//! opspace timings of the operations that benchmarks/pinocchio_cpp/bench.cpp times in
//! Pinocchio, with the same harness, for the side-by-side table of
//! `python benchmarks/run_all.py` (which builds this with `cargo bench --no-run` and runs
//! it interleaved with the C++ binary).
//!
//! ```text
//! compare (--urdf PATH [--free-flyer] | --builtin NAME) [--frame NAME] [--inputs FILE]
//!         [--budget SECONDS] [--name NAME] [--only OP,OP] [--iters N] [--describe]
//! ```
//!
//! States come from FILE (opspace layout: a line "N nq nv", then N lines of
//! q (nq) v (nv) a (nv) tau (nv)) or, without it, 64 seeded random states. Each
//! operation is run over the states in turn, in samples of about 0.5 ms, for the
//! time budget; the JSON gives the median, minimum and quartiles of the per-call time.
//! With `--iters N` each operation is instead run N times, untimed, inside
//! `bench_run_iters` (for `valgrind --tool=callgrind --toggle-collect='*bench_run_iters*'`).
//! `--describe` prints the model's coordinates (for run_all.py's conversion of
//! Pinocchio-layout states) instead of timing.
//!
//! Operations (the same outputs as the Pinocchio rows):
//! - `fk`: [`kinematics::forward_kinematics`] (every body's world pose);
//! - `fk_jac`: [`kinematics::forward_kinematics_support`] (FK of the frame's support, as
//!   Pinocchio's computeFrameJacobian does) then [`kinematics::frame_jacobian`] of the
//!   frame origin, world axes;
//! - `rnea`: [`dynamics::rnea`] (q, v, q̈) → Γ;
//! - `crba`: [`dynamics::crba`] → A, full and symmetric;
//! - `aba`: [`dynamics::aba`] (q, v, Γ) → q̈;
//! - `gravity`: [`dynamics::gravity`] → g;
//! - `lambda`: Λ of the frame's 6-D task: CRBA, the sparse LTDL factor of A, the frame
//!   Jacobian (from CRBA's poses), Λ⁻¹ = (J L⁻¹) D⁻¹ (J L⁻¹)ᵀ and Λ by Cholesky
//!   (`opspace::dynamics::{lambda_inverse, invert_lambda}`);
//! - `step`: one [`opspace::sim::Simulator::step`] (semi-implicit Euler over ABA, 1 ms) from
//!   state k under the constant torque Γ_k (the state is set first, which also clears the
//!   simulator's log, so the log does not grow);
//! - `tick`: one [`opspace::control::OpspaceController`] torque (the frame's 6-D pose task,
//!   goal (0.4, 0.1, 0.5) and identity orientation, direction-cosine error, kp 100, kv 20, and a
//!   posture q_d = state 0, kp 10, kv 2, in its null space): the control tick of run_all.py's
//!   Python rows, without the Python crossing (no peer: Pinocchio and MuJoCo have no
//!   operational-space controller).

use nalgebra::DMatrix;
use opspace::kinematics::{self, Expressed};
use opspace::task::dynamics::{self as osd, Regularization, TaskDynamics};
use opspace::control::orientation::OrientationError;
use opspace::control::{Controller, FrameTask, OpspaceController, Posture};
use opspace::sim::{Integrator, SimConfig, Simulator};
use opspace::spatial::Vec3;
use opspace::{dynamics, Data, Model};
use std::hint::black_box;
use std::time::Instant;

struct Stats {
    median: f64,
    min: f64,
    p25: f64,
    p75: f64,
    samples: usize,
    iters: usize,
}

/// Same harness as the C++ side: calibrate to ~0.5 ms samples after a warm-up, then take
/// samples for `budget` seconds (at least 5); statistics of the per-call time in ns.
fn measure(mut f: impl FnMut(usize), nstates: usize, budget: f64) -> Stats {
    let mut k = 0usize;
    let mut run = |iters: usize, k: &mut usize| {
        let t0 = Instant::now();
        for _ in 0..iters {
            f(*k);
            *k = if *k + 1 == nstates { 0 } else { *k + 1 };
        }
        t0.elapsed().as_nanos() as f64
    };
    let mut iters = 1usize;
    let mut t;
    loop {
        t = run(iters, &mut k);
        if t >= 2e5 {
            break;
        }
        iters *= 2;
    }
    iters = ((iters as f64 * 5e5 / t) as usize).max(1);
    let mut per_call = Vec::new();
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < budget || per_call.len() < 5 {
        per_call.push(run(iters, &mut k) / iters as f64);
    }
    per_call.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| per_call[(p * (per_call.len() - 1) as f64 + 0.5) as usize];
    Stats { median: q(0.5), min: per_call[0], p25: q(0.25), p75: q(0.75), samples: per_call.len(), iters }
}

/// Runs `f` n times on states 0, 1, ... (cycling); not inlined so that callgrind can
/// count exactly these calls.
#[inline(never)]
fn bench_run_iters(mut f: impl FnMut(usize), nstates: usize, n: usize) {
    let mut k = 0;
    for _ in 0..n {
        f(k);
        k = if k + 1 == nstates { 0 } else { k + 1 };
    }
}

fn usage() -> ! {
    eprintln!("usage: compare (--urdf PATH [--free-flyer] | --builtin NAME) [--frame NAME] [--inputs FILE] [--budget S] [--name NAME] [--only OPS] [--iters N] [--describe]");
    std::process::exit(2)
}

fn fail(msg: String) -> ! {
    eprintln!("compare: {msg}");
    std::process::exit(2)
}

struct States {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
}

fn read_states(path: &str, m: &Model) -> States {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(format!("{path}: {e}")));
    let mut it = text.split_whitespace();
    let mut num = || -> f64 {
        it.next().unwrap_or_else(|| fail(format!("{path}: too short"))).parse().unwrap_or_else(|e| fail(format!("{path}: {e}")))
    };
    let (n, nq, nv) = (num() as usize, num() as usize, num() as usize);
    if nq != m.nq || nv != m.nv {
        fail(format!("{path}: header says nq = {nq}, nv = {nv}; the model has nq = {}, nv = {}", m.nq, m.nv));
    }
    let mut s = States { q: vec![], v: vec![], a: vec![], tau: vec![] };
    for _ in 0..n {
        s.q.push((0..nq).map(|_| num()).collect());
        s.v.push((0..nv).map(|_| num()).collect());
        s.a.push((0..nv).map(|_| num()).collect());
        s.tau.push((0..nv).map(|_| num()).collect());
    }
    s
}

fn random_states(m: &Model) -> States {
    let mut rng = opspace::rng::Rng::new(0);
    let mut s = States { q: vec![], v: vec![], a: vec![], tau: vec![] };
    for _ in 0..64 {
        s.q.push(m.random_configuration_with(&mut rng));
        let mut u = || (0..m.nv).map(|_| 2.0 * rng.uniform() - 1.0).collect::<Vec<f64>>();
        s.v.push(u());
        s.a.push(u());
        s.tau.push(u());
    }
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut urdf, mut builtin, mut frame, mut inputs, mut name, mut only) = (None, None, None, None, None, None);
    let (mut free_flyer, mut describe, mut budget, mut iters) = (false, false, 0.2f64, 0usize);
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut next = || it.next().cloned().unwrap_or_else(|| usage());
        match arg.as_str() {
            "--urdf" => urdf = Some(next()),
            "--builtin" => builtin = Some(next()),
            "--free-flyer" => free_flyer = true,
            "--frame" => frame = Some(next()),
            "--inputs" => inputs = Some(next()),
            "--budget" => budget = next().parse().unwrap_or_else(|_| usage()),
            "--name" => name = Some(next()),
            "--only" => only = Some(next()),
            "--describe" => describe = true,
            "--iters" => iters = next().parse().unwrap_or_else(|_| usage()),
            "--bench" => {} // passed by `cargo bench`
            _ => usage(),
        }
    }
    let model = match (&urdf, &builtin) {
        (Some(p), None) => {
            let opts = opspace::io::UrdfOptions { floating_base: free_flyer, ..Default::default() };
            opspace::io::load_urdf_file(p, &opts).unwrap_or_else(|e| fail(format!("{p}: {e}")))
        }
        (None, Some(b)) => opspace::io::models::load(b).unwrap_or_else(|e| fail(e.to_string())),
        _ => usage(),
    };
    let m = &model;
    let fid = match &frame {
        Some(f) => m.frame_id(f).unwrap_or_else(|e| fail(e.to_string())),
        None => m.frames.len() - 1,
    };
    if describe {
        let joints: Vec<String> = m
            .joints
            .iter()
            .map(|j| format!("{{\"name\": \"{}\", \"kind\": \"{}\", \"nq\": {}, \"nv\": {}}}", j.name, j.kind.name(), j.nq, j.nv))
            .collect();
        println!("{{\"nq\": {}, \"nv\": {}, \"frame\": \"{}\", \"joints\": [{}]}}", m.nq, m.nv, m.frames[fid].name, joints.join(", "));
        return;
    }
    let st = match &inputs {
        Some(p) => read_states(p, m),
        None => random_states(m),
    };
    let ns = st.q.len();
    if ns == 0 {
        fail("no states".into());
    }
    let nv = m.nv;
    let mut d = Data::new(m);
    let j = DMatrix::<f64>::zeros(6, nv);
    let td = TaskDynamics::new(6, nv);

    // Self-check once: A q̈ + b + g = Γ with q̈ from ABA (guards against a broken build).
    {
        dynamics::crba(m, &mut d, &st.q[0]).unwrap();
        let a = d.dynamics.mass_matrix.clone();
        let zeros = vec![0.0; nv];
        dynamics::rnea(m, &mut d, &st.q[0], &st.v[0], &zeros, None).unwrap();
        let b = d.dynamics.tau.clone();
        dynamics::aba(m, &mut d, &st.q[0], &st.v[0], &st.tau[0], None).unwrap();
        let tau = nalgebra::DVector::from_column_slice(&st.tau[0]);
        let err = (&a * &d.dynamics.ddq + b - &tau).norm();
        if !(err < 1e-8 * (1.0 + tau.norm())) {
            fail(format!("self-check failed: |A aba + b - tau| = {err:e}"));
        }
    }

    let config = SimConfig { dt: 1e-3, integrator: Integrator::SemiImplicitEuler, ..Default::default() };
    let sim = Simulator::new(m.clone(), config).unwrap_or_else(|e| fail(e.to_string()));
    let task = FrameTask::pose(m, &m.frames[fid].name, OrientationError::DirectionCosines)
        .and_then(|t| t.with_goal(&[0.4, 0.1, 0.5]))
        .and_then(|t| t.with_gains(100.0, 20.0))
        .unwrap_or_else(|e| fail(e.to_string()));
    let posture = Posture::new(&st.q[0], 10.0, 2.0).unwrap_or_else(|e| fail(e.to_string()));
    let ctl = OpspaceController::new(m.clone())
        .with_task(task)
        .and_then(|c| c.with_posture(posture))
        .unwrap_or_else(|e| fail(e.to_string()));
    let out_tau = vec![0.0; nv];
    let mut b = Bench { m, d, j, td, st, fid, sim, ctl, out_tau };
    let mut out = String::new();
    for (id, op) in OPS.iter().enumerate() {
        if let Some(o) = &only {
            if !o.split(',').any(|x| x == *op) {
                continue;
            }
        }
        if !out.is_empty() {
            out.push_str(", ");
        }
        if iters > 0 {
            bench_run_iters(|k| b.call(id, k), ns, iters);
            out.push_str(&format!("\"{op}\": {{\"iters\": {iters}}}"));
            continue;
        }
        let s = measure(|k| b.call(id, k), ns, budget);
        out.push_str(&format!(
            "\"{op}\": {{\"median_ns\": {:.2}, \"min_ns\": {:.2}, \"p25_ns\": {:.2}, \"p75_ns\": {:.2}, \"samples\": {}, \"iters_per_sample\": {}}}",
            s.median, s.min, s.p25, s.p75, s.samples, s.iters
        ));
    }
    println!(
        "{{\"impl\": \"opspace-rust\", \"name\": \"{}\", \"nq\": {}, \"nv\": {}, \"frame\": \"{}\", \"states\": {}, \"results\": {{{}}}}}",
        name.as_deref().unwrap_or(&m.name),
        m.nq,
        m.nv,
        m.frames[fid].name,
        ns,
        out
    );
}

const OPS: &[&str] = &["fk", "fk_jac", "rnea", "crba", "aba", "gravity", "lambda", "step", "tick"];

/// The `step` row's controller: a constant Γ.
struct ConstantTorque<'a>(&'a [f64]);

impl Controller for ConstantTorque<'_> {
    fn torque(&mut self, _t: f64, _q: &[f64], _v: &[f64], out_tau: &mut [f64]) -> opspace::Result<()> {
        out_tau.copy_from_slice(self.0);
        Ok(())
    }
}

/// The model, the workspace and the fixed states of one run.
struct Bench<'a> {
    m: &'a Model,
    d: Data,
    j: DMatrix<f64>,
    td: TaskDynamics,
    st: States,
    fid: usize,
    sim: Simulator,
    ctl: OpspaceController,
    out_tau: Vec<f64>,
}

impl Bench<'_> {
    /// One call of operation `OPS[op]` on state `k`; the outputs go through `black_box`.
    #[inline(always)]
    fn call(&mut self, op: usize, k: usize) {
        let Bench { m, d, j, td, st, fid, sim, ctl, out_tau } = self;
        let (m, fid, q) = (*m, *fid, black_box(&st.q[k][..]));
        match op {
            0 => {  // fk
                kinematics::forward_kinematics(m, d, q).unwrap();
                black_box(&d.kinematics.o_m_i);
            }
            1 => {  // fk_jac
                kinematics::forward_kinematics_support(m, d, q, fid).unwrap();
                kinematics::frame_jacobian(m, d, fid, &Vec3::zeros(), Expressed::World, j).unwrap();
                black_box(&j);
            }
            2 => {  // rnea
                dynamics::rnea(m, d, q, &st.v[k], &st.a[k], None).unwrap();
                black_box(&d.dynamics.tau);
            }
            3 => {  // crba
                dynamics::crba(m, d, q).unwrap();
                black_box(&d.dynamics.mass_matrix);
            }
            4 => {  // aba
                dynamics::aba(m, d, q, &st.v[k], &st.tau[k], None).unwrap();
                black_box(&d.dynamics.ddq);
            }
            5 => {  // gravity
                dynamics::gravity(m, d, q).unwrap();
                black_box(&d.dynamics.g);
            }
            6 => {  // lambda
                lambda_route(m, d, q, fid, j, td);
                black_box(&td.lambda);
            }
            7 => {  // step
                sim.set_state(q, &st.v[k], 0.0).unwrap();
                sim.step(&mut ConstantTorque(&st.tau[k])).unwrap();
                black_box(&sim.q);
            }
            8 => {  // tick
                ctl.torque(0.0, q, &st.v[k], out_tau).unwrap();
                black_box(&out_tau);
            }
            _ => unreachable!("unknown op {op}"),
        }
    }
}

/// Λ of frame `fid`'s 6-D world task at `q` by the library's route: CRBA (which also
/// places the bodies), the sparse LTDL factor of A, the frame Jacobian,
/// `opspace::dynamics::lambda_inverse` (Λ⁻¹ = Y D⁻¹ Yᵀ, Y = J L⁻¹) and `invert_lambda`
/// (Cholesky; no regularization).
fn lambda_route(m: &Model, d: &mut Data, q: &[f64], fid: usize, j: &mut DMatrix<f64>, td: &mut TaskDynamics) {
    dynamics::crba(m, d, q).unwrap();
    dynamics::factor_mass_matrix(m, d).unwrap();
    kinematics::frame_jacobian(m, d, fid, &Vec3::zeros(), Expressed::World, j).unwrap();
    let f = dynamics::mass_matrix_factor(m, d).unwrap();
    osd::lambda_inverse(&f, j, td).unwrap();
    osd::invert_lambda(Regularization::None, td).unwrap();
}
