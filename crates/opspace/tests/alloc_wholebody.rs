//! A whole-body control tick allocates nothing after set-up (a counting global
//! allocator; its own test binary): supports, the contact-consistent hierarchy with a CoM
//! and a frame task, the posture, the wrench distribution QP, with and without a desired
//! internal tension.

mod common;

use common::legged_tree;
use opspace::control::{ComTask, Contact, ContactKind, Controller, FrameTask, Posture, Tension, WholeBodyController, WholeBodyTask};
use opspace::spatial::Vec3;
use std::sync::atomic::Ordering;

use common::alloc::ALLOCS;
#[global_allocator]
static A: common::alloc::Counting = common::alloc::Counting;

#[test]
fn whole_body_tick_allocates_nothing() {
    common::alloc::track_this_thread();
    let (mut done, mut with_tension) = (0, 0);
    for seed in 0..40 {
        let tension = seed % 2 == 1;
        let m = legged_tree(seed);
        if m.frame_id("foot2").is_err() || m.nv < 18 {
            continue;
        }
        let q = m.random_configuration(seed);
        let v: Vec<f64> = (0..m.nv).map(|i| 0.01 * i as f64).collect();
        let contacts = vec![
            Contact::new(&m, "foot0", ContactKind::Surface { size: Some((0.1, 0.05)) }, 0.7, None).unwrap(),
            Contact::new(&m, "foot1", ContactKind::Point, 0.7, Some(Vec3::new(0.0, 0.0, 0.01))).unwrap(),
        ];
        let com = ComTask::new(&m, &[0, 1, 2]).unwrap().with_goal(&[0.0, 0.0, 0.5]).unwrap();
        let hand = FrameTask::position(&m, "foot2", Vec3::zeros()).unwrap().with_goal(&[0.2, 0.1, 0.3]).unwrap();
        let Ok(c) = WholeBodyController::new(m.clone(), contacts) else { continue };
        let mut c = c
            .with_task(WholeBodyTask::Com(com))
            .unwrap()
            .with_task(WholeBodyTask::Frame(hand))
            .unwrap()
            .with_posture(Posture::new(&q, 10.0, 5.0).unwrap())
            .unwrap();
        if tension {
            let WholeBodyController { distribution, contacts, .. } = &mut c;
            distribution.set_tensions(contacts, &[Tension { a: 0, b: 1, value: 5.0 }]).unwrap();
        }
        let mut tau = vec![0.0; m.nv];
        let mut t = 0.0;
        if c.torque(t, &q, &v, &mut tau).is_err() {
            continue; // a singular task on this tree
        }
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..20 {
            t += 1e-3;
            c.torque(t, &q, &v, &mut tau).unwrap();
        }
        assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0, "seed {seed}: whole-body tick (tension: {tension})");
        done += 1;
        with_tension += tension as usize;
    }
    assert!(done >= 3 && with_tension >= 1, "only {done} trees, {with_tension} with a tension");
}
