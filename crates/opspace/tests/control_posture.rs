//! The posture's acceleration q̈₀ = −k_p (q ⊖ q_d) − k_v q̇ against `Model::difference`, on
//! models without quaternions (the entry-by-entry path) and with them (joint by joint).

mod common;

use common::control::*;
use nalgebra::DVector;
use opspace::control::opspace_controller::PostureWork;
use opspace::control::Posture;
use opspace::rng::Rng;

#[test]
fn the_posture_acceleration_is_minus_kp_difference_minus_kv_v() {
    let mut rng = Rng::new(31);
    let models = [arm7(3), floating_tree(4), opspace::io::models::rp_arm().unwrap()];
    assert!(models[1].nq > models[1].nv && models[2].nq == models[2].nv);
    for model in &models {
        for _ in 0..20 {
            let qd = model.random_configuration_with(&mut rng);
            let q = model.random_configuration_with(&mut rng);
            let v: Vec<f64> = (0..model.nv).map(|_| rng.normal()).collect();
            let (kp, kv) = (7.0, 1.5);
            let p = Posture::new(&qd, kp, kv).unwrap();
            p.check(model).unwrap();
            let mut ws = PostureWork::new(model.nv, model.nq);
            let mut out = DVector::zeros(model.nv);
            p.acceleration(model, 0.0, &q, &v, &mut ws, &mut out).unwrap();
            let mut e = vec![0.0; model.nv];
            model.difference(&qd, &q, &mut e).unwrap();
            for i in 0..model.nv {
                assert_eq!(out[i], -kp * e[i] - kv * v[i], "nq {} nv {}: entry {i}", model.nq, model.nv);
            }
            // a q of the wrong length is an error, not a panic
            assert!(p.acceleration(model, 0.0, &q[1..], &v, &mut ws, &mut out).is_err());
        }
    }
}
