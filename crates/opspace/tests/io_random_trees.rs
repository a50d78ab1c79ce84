//! Property tests over random kinematic trees (tests/common): the builder's
//! invariants, FK against an independent recursion over the description, the
//! merged inertias against the links', and the frame Jacobians and J̇ against
//! central finite differences, in world and local axes.

mod common;

use common::{log3, random_tree_builder, random_v, step};
use nalgebra::{DMatrix, DVector, Vector6};
use opspace::kinematics::{self, Expressed};
use opspace::model::{JointKind, ModelBuilder};
use opspace::rng::Rng;
use opspace::spatial::{axis_angle, quat_to_rot, Mat3, Transform, Vec3};
use opspace::{Data, Model};
use std::collections::HashMap;

const SEEDS: u64 = 300;

/// World pose of every link, computed from the description alone.
fn reference_link_poses(b: &ModelBuilder, m: &Model, q: &[f64]) -> HashMap<String, Transform> {
    let idx_q: HashMap<&str, usize> = m.joints.iter().map(|j| (j.name.as_str(), j.idx_q)).collect();
    let parent_joint: HashMap<&str, usize> = b.joints.iter().enumerate().map(|(k, j)| (j.child.as_str(), k)).collect();
    let mut out = HashMap::new();
    fn pose(
        link: &str,
        b: &ModelBuilder,
        q: &[f64],
        idx_q: &HashMap<&str, usize>,
        parent_joint: &HashMap<&str, usize>,
        out: &mut HashMap<String, Transform>,
    ) -> Transform {
        if let Some(t) = out.get(link) {
            return *t;
        }
        let t = match parent_joint.get(link) {
            None if b.floating_base => {
                Transform::new(quat_to_rot(q[3], q[4], q[5], q[6]), Vec3::new(q[0], q[1], q[2]))
            }
            None => Transform::identity(),
            Some(&k) => {
                let j = &b.joints[k];
                let tp = pose(&j.parent, b, q, idx_q, parent_joint, out);
                let motion = match j.kind {
                    JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                        Transform::rotation(axis_angle(&axis.normalize(), q[idx_q[j.name.as_str()]]))
                    }
                    JointKind::Prismatic { axis } => Transform::translation(axis.normalize() * q[idx_q[j.name.as_str()]]),
                    JointKind::Floating => {
                        let i = idx_q[j.name.as_str()];
                        Transform::new(quat_to_rot(q[i + 3], q[i + 4], q[i + 5], q[i + 6]), Vec3::new(q[i], q[i + 1], q[i + 2]))
                    }
                    JointKind::Ball => {
                        let i = idx_q[j.name.as_str()];
                        Transform::rotation(quat_to_rot(q[i], q[i + 1], q[i + 2], q[i + 3]))
                    }
                    JointKind::Fixed => Transform::identity(),
                };
                tp.compose(&j.origin).compose(&motion)
            }
        };
        out.insert(link.to_string(), t);
        t
    }
    for l in &b.links {
        pose(&l.name, b, q, &idx_q, &parent_joint, &mut out);
    }
    out
}

fn max_abs_diff(a: &Transform, b: &Transform) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max()
}

#[test]
fn random_trees_build_with_the_builders_invariants() {
    for seed in 0..SEEDS {
        let b = random_tree_builder(seed);
        let m = b.build().unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        for (i, p) in m.parent.iter().enumerate() {
            assert!(p.is_none_or(|p| p < i), "seed {seed}: parent[{i}] = {p:?}");
        }
        let moving: Vec<_> = b.joints.iter().filter(|j| j.kind != JointKind::Fixed).collect();
        let fb = usize::from(b.floating_base);
        assert_eq!(m.nbodies(), moving.len() + fb, "seed {seed}");
        assert_eq!(m.nq, moving.iter().map(|j| j.kind.nq()).sum::<usize>() + 7 * fb, "seed {seed}");
        assert_eq!(m.nv, moving.iter().map(|j| j.kind.nv()).sum::<usize>() + 6 * fb, "seed {seed}");
        assert_eq!(m.nq, m.lower.len());
        assert_eq!(m.nv, m.velocity_limit.len());
        // coordinates tile q and v
        let (mut iq, mut iv) = (0, 0);
        for j in &m.joints {
            assert_eq!((j.idx_q, j.idx_v), (iq, iv), "seed {seed}");
            iq += j.nq;
            iv += j.nv;
        }
        for l in &b.links {
            let f = m.frame_id(&l.name).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert_eq!(m.frames[f].name, l.name);
        }
        // every joint has a frame, links keep their names, frame names are unique
        assert_eq!(m.frames.len(), b.links.len() + b.joints.len() + fb + b.frames.len(), "seed {seed}");
        let mut names = m.frame_names();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), m.frames.len(), "seed {seed}: duplicate frame names");
        let total: f64 = b.links.iter().map(|l| l.inertia.mass).sum();
        assert!((m.total_mass - total).abs() < 1e-12);
    }
}

#[test]
fn random_trees_fk_matches_an_independent_recursion_and_inertias_merge() {
    for seed in 0..SEEDS {
        let b = random_tree_builder(seed);
        let m = b.build().unwrap();
        let mut d = Data::new(&m);
        for k in 0..3 {
            let q = m.random_configuration(seed * 7 + k);
            kinematics::forward_kinematics(&m, &mut d, &q).unwrap();
            let reference = reference_link_poses(&b, &m, &q);
            for l in &b.links {
                let f = m.frame_id(&l.name).unwrap();
                let t = kinematics::frame_pose(&m, &d, f).unwrap();
                let e = max_abs_diff(&t, &reference[&l.name]);
                assert!(e < 1e-12, "seed {seed}: link {} off by {e:e}", l.name);
            }
            // Mass, first and second moments about the world origin of the moving links:
            // from the links one by one, and from the merged bodies.
            let (mut m0, mut h0, mut i0) = (0.0, Vec3::zeros(), Mat3::zeros());
            for l in &b.links {
                if m.frames[m.frame_id(&l.name).unwrap()].body.is_none() {
                    continue;
                }
                let w = l.inertia.transformed(&reference[&l.name]);
                m0 += w.mass;
                h0 += w.com * w.mass;
                i0 += w.inertia_origin();
            }
            let (mut m1, mut h1, mut i1) = (0.0, Vec3::zeros(), Mat3::zeros());
            for (bi, inertia) in m.inertias.iter().enumerate() {
                let w = inertia.transformed(&d.kinematics.o_m_i[bi]);
                m1 += w.mass;
                h1 += w.com * w.mass;
                i1 += w.inertia_origin();
            }
            let scale = 1.0 + i0.abs().max();
            assert!((m0 - m1).abs() < 1e-12, "seed {seed}: mass {m0} vs {m1}");
            assert!((h0 - h1).abs().max() < 1e-12 * (1.0 + h0.norm()), "seed {seed}: first moment");
            assert!((i0 - i1).abs().max() < 1e-11 * scale, "seed {seed}: second moment {i0} vs {i1}");
        }
    }
}

/// World position of `point` (frame coordinates) and orientation of `frame` at q.
fn pose_at(m: &Model, d: &mut Data, q: &[f64], frame: usize, point: &Vec3) -> (Vec3, Mat3) {
    kinematics::forward_kinematics(m, d, q).unwrap();
    let x = kinematics::frame_pose(m, d, frame).unwrap();
    (x.act_point(point), x.rot)
}

fn jacobian_at(m: &Model, d: &mut Data, q: &[f64], frame: usize, point: &Vec3, e: Expressed) -> DMatrix<f64> {
    kinematics::forward_kinematics(m, d, q).unwrap();
    let mut j = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, d, frame, point, e, &mut j).unwrap();
    j
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let scale = 1.0 + b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let err = a.iter().zip(b).fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    assert!(err <= tol * scale, "{what}: error {err:e} (scale {scale:e})\n got {a:?}\nwant {b:?}");
}

#[test]
fn random_trees_jacobians_match_finite_differences() {
    let eps = 1e-5;
    let mut checked = 0;
    for seed in 0..SEEDS {
        let m = random_tree_builder(seed).build().unwrap();
        let mut d = Data::new(&m);
        let mut rng = Rng::new(1000 + seed);
        let q = m.random_configuration(seed);
        for frame in 0..m.frames.len() {
            let point = if rng.below(2) == 0 { Vec3::zeros() } else { Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.3 };
            let v = random_v(&m, &mut rng);
            let (qp, qm) = (step(&m, &q, &v, eps), step(&m, &q, &v, -eps));
            let (_, r0) = pose_at(&m, &mut d, &q, frame, &point);
            let (pp, rp) = pose_at(&m, &mut d, &qp, frame, &point);
            let (pm, rm) = pose_at(&m, &mut d, &qm, frame, &point);
            let lin_w = (pp - pm) / (2.0 * eps);
            let ang_w = log3(&(rp * rm.transpose())) / (2.0 * eps);
            let ang_l = log3(&(rm.transpose() * rp)) / (2.0 * eps);
            let lin_l = r0.transpose() * lin_w;
            let fd_w = [lin_w.as_slice(), ang_w.as_slice()].concat();
            let fd_l = [lin_l.as_slice(), ang_l.as_slice()].concat();
            let vv = DVector::from_column_slice(&v);
            let jw = jacobian_at(&m, &mut d, &q, frame, &point, Expressed::World) * &vv;
            let jl = jacobian_at(&m, &mut d, &q, frame, &point, Expressed::Local) * &vv;
            let name = &m.frames[frame].name;
            assert_close(jw.as_slice(), &fd_w, 1e-6, &format!("seed {seed} frame {name}: world J v"));
            assert_close(jl.as_slice(), &fd_l, 1e-6, &format!("seed {seed} frame {name}: local J v"));
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} frames checked");
}

#[test]
fn random_trees_jacobian_dot_matches_finite_differences() {
    let eps = 1e-5;
    for seed in 0..SEEDS {
        let m = random_tree_builder(seed).build().unwrap();
        let mut d = Data::new(&m);
        let mut rng = Rng::new(5000 + seed);
        let q = m.random_configuration(seed + 1);
        let v = random_v(&m, &mut rng);
        let vv = DVector::from_column_slice(&v);
        let (qp, qm) = (step(&m, &q, &v, eps), step(&m, &q, &v, -eps));
        for frame in 0..m.frames.len() {
            let point = if rng.below(2) == 0 { Vec3::zeros() } else { Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.3 };
            let name = &m.frames[frame].name;
            for e in [Expressed::World, Expressed::Local] {
                // J̇ = d/dt J(q(t)) along q(t) = q ⊕ t v.
                let jdot_fd = (jacobian_at(&m, &mut d, &qp, frame, &point, e) - jacobian_at(&m, &mut d, &qm, frame, &point, e)) / (2.0 * eps);
                kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
                let mut jdot = DMatrix::zeros(6, m.nv);
                kinematics::frame_jacobian_dot(&m, &d, frame, &point, e, &mut jdot).unwrap();
                assert_close(jdot.as_slice(), jdot_fd.as_slice(), 1e-6, &format!("seed {seed} frame {name} {e:?}: J̇"));
                // J̇ q̇: in world axes it is (d/dt ⁰J) q̇; in local axes, that vector in the frame's axes.
                let world_fd: DVector<f64> = {
                    let jp = jacobian_at(&m, &mut d, &qp, frame, &point, Expressed::World);
                    let jm = jacobian_at(&m, &mut d, &qm, frame, &point, Expressed::World);
                    (jp - jm) * &vv / (2.0 * eps)
                };
                kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
                let a = kinematics::frame_jacobian_dot_times_v(&m, &d, frame, &point, e).unwrap();
                let want: Vector6<f64> = match e {
                    Expressed::World => Vector6::from_column_slice(world_fd.as_slice()),
                    Expressed::Local => {
                        let rt = kinematics::frame_pose(&m, &d, frame).unwrap().rot.transpose();
                        let l = rt * Vec3::new(world_fd[0], world_fd[1], world_fd[2]);
                        let w = rt * Vec3::new(world_fd[3], world_fd[4], world_fd[5]);
                        Vector6::new(l.x, l.y, l.z, w.x, w.y, w.z)
                    }
                };
                assert_close(a.as_slice(), want.as_slice(), 1e-6, &format!("seed {seed} frame {name} {e:?}: J̇q̇"));
                // and the velocity is J q̇
                let vel = kinematics::frame_velocity(&m, &d, frame, &point, e).unwrap();
                let jv = jacobian_at(&m, &mut d, &q, frame, &point, e) * &vv;
                assert_close(vel.as_slice(), jv.as_slice(), 1e-12, &format!("seed {seed} frame {name} {e:?}: V = J q̇"));
            }
        }
    }
}

#[test]
fn random_trees_difference_inverts_integrate_also_for_small_steps() {
    // (Model::difference used an acos-based rotation log whose error is about
    // 1e-16/θ: for steps of 1e-6 it was wrong in the third digit.)
    for seed in 0..SEEDS {
        let m = random_tree_builder(seed).build().unwrap();
        let mut rng = Rng::new(9000 + seed);
        let q = m.random_configuration(seed + 2);
        let v = random_v(&m, &mut rng);
        for (dt, tol) in [(0.3, 1e-12), (1e-6, 1e-8)] {
            let q1 = step(&m, &q, &v, dt);
            let mut back = vec![0.0; m.nv];
            m.difference(&q, &q1, &mut back).unwrap();
            let got: Vec<f64> = back.iter().map(|x| x / dt).collect();
            assert_close(&got, &v, tol, &format!("seed {seed}: difference(q, q ⊕ {dt} v) / {dt}"));
        }
    }
}
