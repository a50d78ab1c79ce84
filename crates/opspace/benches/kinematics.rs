//! Forward kinematics and frame Jacobians of the built-in models.
//! Compare with Pinocchio in one run with `python benchmarks/bench_kinematics.py`.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use opspace::kinematics::{self, Expressed};
use opspace::spatial::Vec3;
use opspace::Data;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for name in opspace::io::models::NAMES {
        let m = opspace::io::models::load(name).unwrap();
        let mut d = Data::new(&m);
        let q = m.random_configuration(0);
        let f = m.frames.len() - 1;
        let mut j = DMatrix::zeros(6, m.nv);
        c.bench_function(&format!("{name}/fk"), |b| {
            b.iter(|| kinematics::forward_kinematics(&m, &mut d, black_box(&q)).unwrap())
        });
        c.bench_function(&format!("{name}/fk+frame_jacobian"), |b| {
            b.iter(|| {
                kinematics::forward_kinematics(&m, &mut d, black_box(&q)).unwrap();
                kinematics::frame_jacobian(&m, &d, f, &Vec3::zeros(), Expressed::World, &mut j).unwrap();
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
