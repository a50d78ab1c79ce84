//! CRBA writes A on its branch-induced pattern only (it does not clear A per call): the
//! entries of two dofs on different branches are exactly zero, whatever ran before in the
//! workspace; a workspace reused across configurations gives exactly the A of a fresh one;
//! the armature sits on the diagonal. Fixed and floating bases (the floating base's six rows
//! are formed as a block), on the built-in models and random trees.

mod common;

use common::dynamics::*;
use opspace::dynamics;
use opspace::{Data, Model};

/// Whether dof `a` is dof `b` or one of its ancestors (walking λ from b).
fn is_ancestor_dof(model: &Model, a: usize, b: usize) -> bool {
    let mut d = b;
    while d != usize::MAX {
        if d == a {
            return true;
        }
        d = model.dof_parent[d];
    }
    false
}

#[test]
fn crba_keeps_structural_zeros_and_reused_workspace_equals_fresh() {
    for (mi, model) in test_models().iter().enumerate() {
        let n = model.nv;
        let mut reused = Data::new(model);
        for s in 0..4u64 {
            let q = model.random_configuration(500 + 7 * mi as u64 + s);
            dynamics::crba(model, &mut reused, &q).unwrap();
            // other algorithms in between do not touch A's zeros either
            dynamics::factor_mass_matrix(model, &mut reused).unwrap();
            dynamics::rnea(model, &mut reused, &q, &vec![0.3; n], &vec![-0.2; n], None).unwrap();
            let mut fresh = Data::new(model);
            dynamics::crba(model, &mut fresh, &q).unwrap();
            let (a, af) = (&reused.dynamics.mass_matrix, &fresh.dynamics.mass_matrix);
            assert_eq!(a, af, "{}: A in a reused workspace differs from a fresh one's", model.name);
            for r in 0..n {
                for c in 0..n {
                    let related = is_ancestor_dof(model, r, c) || is_ancestor_dof(model, c, r);
                    if related {
                        assert_eq!(a[(r, c)], a[(c, r)], "{}: A not exactly symmetric at ({r}, {c})", model.name);
                    } else {
                        assert_eq!(a[(r, c)], 0.0, "{}: A[{r}, {c}] of two branches is not exactly zero", model.name);
                    }
                }
                assert!(a[(r, r)] > 0.0, "{}: A[{r}, {r}] = {}", model.name, a[(r, r)]);
            }
        }
    }
}

#[test]
fn armature_is_added_on_the_diagonal_only() {
    for (mi, model) in test_models().iter().enumerate() {
        let n = model.nv;
        let mut with = model.clone();
        for (k, x) in with.armature.iter_mut().enumerate() {
            *x = 0.01 * (k + 1) as f64;
        }
        let q = model.random_configuration(900 + mi as u64);
        let (mut d0, mut d1) = (Data::new(model), Data::new(&with));
        dynamics::crba(model, &mut d0, &q).unwrap();
        dynamics::crba(&with, &mut d1, &q).unwrap();
        let (a0, a1) = (&d0.dynamics.mass_matrix, &d1.dynamics.mass_matrix);
        for r in 0..n {
            for c in 0..n {
                let expected = a0[(r, c)] + if r == c { with.armature[r] } else { 0.0 };
                assert_eq!(a1[(r, c)], expected, "{}: A + armature at ({r}, {c})", model.name);
            }
        }
    }
}
