//! RNEA, CRBA, ABA, the gravity pass and the LTDL factorization on planar_2r,
//! the built-in Panda and Talos (example-robot-data's talos_reduced.urdf with a
//! floating base, nv = 38, when that package is installed). Pinocchio 4.1 C++
//! on this machine (issue 3): Panda RNEA 0.83 µs, CRBA 0.56 µs, ABA 1.6 µs;
//! Talos RNEA 5.5 µs, CRBA 4.1 µs, ABA 10.9 µs. `python benchmarks/bench_dynamics.py`
//! compares from Python, side by side.

use criterion::{criterion_group, criterion_main, Criterion};
use opspace::{dynamics, Data, Model};
use std::hint::black_box;

#[path = "../tests/dynamics_common/mod.rs"]
#[allow(dead_code)]
mod dynamics_common;

/// The robots folder of the PyPI package example-robot-data, if installed.
fn erd_robots() -> Option<std::path::PathBuf> {
    if let Ok(p) = std::env::var("ERD_ROBOTS") {
        return Some(p.into());
    }
    let out = std::process::Command::new("python3")
        .args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
        .output()
        .ok()?;
    let p = std::path::PathBuf::from(String::from_utf8(out.stdout).ok()?.trim()).join("cmeel.prefix/share/example-robot-data/robots");
    p.is_dir().then_some(p)
}

fn models() -> Vec<(String, Model)> {
    let mut v = vec![("planar_2r".to_string(), opspace::io::models::load("planar_2r").unwrap())];
    if opspace::io::models::NAMES.contains(&"panda") {
        v.push(("panda".to_string(), opspace::io::models::load("panda").unwrap()));
    } else {
        v.push(("panda_like".to_string(), dynamics_common::panda_like()));
    }
    match erd_robots() {
        Some(root) => {
            let opts = opspace::io::urdf::UrdfOptions { floating_base: true, ..Default::default() };
            match opspace::io::urdf::load_urdf_file(root.join("talos_data/robots/talos_reduced.urdf"), &opts) {
                Ok(m) => v.push(("talos".to_string(), m)),
                Err(e) => eprintln!("talos not loaded: {e}"),
            }
        }
        None => eprintln!("example-robot-data not found (set ERD_ROBOTS): no Talos benchmark"),
    }
    v
}

fn bench(c: &mut Criterion) {
    for (name, m) in models() {
        let mut d = Data::new(&m);
        let q = m.random_configuration(0);
        let v: Vec<f64> = (0..m.nv).map(|k| 0.3 - 0.1 * k as f64).collect();
        let a: Vec<f64> = (0..m.nv).map(|k| 0.2 + 0.05 * k as f64).collect();
        c.bench_function(&format!("{name}/rnea"), |b| {
            b.iter(|| dynamics::rnea(&m, &mut d, black_box(&q), black_box(&v), black_box(&a), None).unwrap())
        });
        c.bench_function(&format!("{name}/crba"), |b| b.iter(|| dynamics::crba(&m, &mut d, black_box(&q)).unwrap()));
        c.bench_function(&format!("{name}/aba"), |b| {
            b.iter(|| dynamics::aba(&m, &mut d, black_box(&q), black_box(&v), black_box(&a), None).unwrap())
        });
        c.bench_function(&format!("{name}/gravity"), |b| b.iter(|| dynamics::gravity(&m, &mut d, black_box(&q)).unwrap()));
        c.bench_function(&format!("{name}/crba+ltdl"), |b| {
            b.iter(|| {
                dynamics::crba(&m, &mut d, black_box(&q)).unwrap();
                dynamics::factor_mass_matrix(&m, &mut d).unwrap();
            })
        });
        dynamics::crba(&m, &mut d, &q).unwrap();
        dynamics::factor_mass_matrix(&m, &mut d).unwrap();
        let mut x = a.clone();
        c.bench_function(&format!("{name}/ltdl_solve"), |b| {
            b.iter(|| dynamics::mass_matrix_solve_in_place(&m, &d, black_box(&mut x)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
