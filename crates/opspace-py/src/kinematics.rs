//! Kinematics on `Robot`: frame poses, Jacobians (world or local axes, at a
//! point of the frame), J̇q̇, J̇ and frame velocities. Batchable (see `convert`).
//! No algorithm lives here.

use crate::convert::*;
use crate::robot::{point_arg, transform_to_slice, PyRobot};
use numpy::PyArrayDyn;
use opspace::kinematics::{self, Expressed};
use opspace::spatial::Vec3;
use opspace::{Data, Model};
use pyo3::prelude::*;

fn expressed_arg(s: &str) -> PyResult<Expressed> {
    s.parse::<Expressed>().py()
}

impl PyRobot {
    /// The shared body of the (q, v, frame) methods: resolves the frame, the
    /// expression and the point, runs FK with velocity for each item, then `f`.
    #[allow(clippy::too_many_arguments)]
    fn with_frame_motion<'py, F>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        expressed: &str,
        point: Option<&Bound<'py, PyAny>>,
        out_shape: &[usize],
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&Model, &Data, usize, &Vec3, Expressed, &mut [f64]) -> opspace::Result<()> + Sync,
    {
        let fr = self.frame(frame)?;
        let e = expressed_arg(expressed)?;
        let pt = point_arg(point)?;
        let p = prepare(&[input("q", q, self.model.nq), input("v", v, self.model.nv)])?;
        run(py, &self.model, &mut self.data, &p, out_shape, |m, d, i, o| {
            kinematics::forward_kinematics_with_velocity(m, d, i[0], i[1])?;
            f(m, d, fr, &pt, e, o)
        })
    }
}

#[pymethods]
impl PyRobot {
    /// World pose (4x4 homogeneous matrix) of `frame` (name or index) at q. Batchable.
    fn frame_pose<'py>(&mut self, py: Python<'py>, q: &Bound<'py, PyAny>, frame: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame(frame)?;
        let p = prepare(&[input("q", q, self.model.nq)])?;
        run(py, &self.model, &mut self.data, &p, &[4, 4], |m, d, i, o| {
            // only the frame's chain: the pose reads nothing else
            kinematics::forward_kinematics_support(m, d, i[0], f)?;
            transform_to_slice(&kinematics::frame_pose(m, d, f)?, o);
            Ok(())
        })
    }

    /// World poses of every frame, (nframes, 4, 4), in `frame_names` order. Batchable.
    fn frame_poses<'py>(&mut self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nf = self.model.frames.len();
        let p = prepare(&[input("q", q, self.model.nq)])?;
        run(py, &self.model, &mut self.data, &p, &[nf, 4, 4], |m, d, i, o| {
            kinematics::forward_kinematics(m, d, i[0])?;
            kinematics::update_frames(m, d);
            for (k, x) in d.kinematics.o_m_f.iter().enumerate() {
                transform_to_slice(x, &mut o[16 * k..16 * (k + 1)]);
            }
            Ok(())
        })
    }

    /// Jacobian (6, nv), rows [linear; angular], of the origin of `frame` (or of
    /// `point`, given in frame coordinates), expressed in "world" (⁰J) or "local"
    /// (¹J) axes. Batchable: q of shape (N, nq) gives (N, 6, nv).
    ///
    /// In Pinocchio's terms, "world" is LOCAL_WORLD_ALIGNED (the velocity of the
    /// frame's origin and its angular velocity, in world axes) and "local" is
    /// LOCAL (the same in the frame's own axes); Pinocchio's WORLD (the spatial
    /// velocity at the world origin) is not offered.
    #[pyo3(signature = (q, frame, expressed="world", point=None))]
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        expressed: &str,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame(frame)?;
        let e = expressed_arg(expressed)?;
        let pt = point_arg(point)?;
        let nv = self.model.nv;
        let p = prepare(&[input("q", q, self.model.nq)])?;
        run(py, &self.model, &mut self.data, &p, &[6, nv], |m, d, i, o| {
            // only the frame's chain: the Jacobian reads nothing else
            kinematics::forward_kinematics_support(m, d, i[0], f)?;
            kinematics::frame_jacobian(m, d, f, &pt, e, &mut row_major_view(o, 6, nv))
        })
    }
}

/// A `Robot` method of (q, v, frame, expressed="world", point=None), the
/// signature written once: `$shape` (may read `$nv`, the model's nv) and the
/// body `|model, data, frame, point, expressed, out|` after FK with velocity
/// (see `with_frame_motion`).
macro_rules! frame_motion_method {
    ($(#[$doc:meta])* $name:ident, |$nv:ident| $shape:expr, $body:expr) => {
        #[pymethods]
        impl PyRobot {
            $(#[$doc])*
            #[pyo3(signature = (q, v, frame, expressed="world", point=None))]
            fn $name<'py>(
                &mut self,
                py: Python<'py>,
                q: &Bound<'py, PyAny>,
                v: &Bound<'py, PyAny>,
                frame: &Bound<'py, PyAny>,
                expressed: &str,
                point: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
                let $nv = self.model.nv;
                self.with_frame_motion(py, q, v, frame, expressed, point, &$shape, $body)
            }
        }
    };
}

frame_motion_method!(
    /// J̇q̇ (6,): the classical acceleration of the frame origin (or `point`) and
    /// the angular acceleration at q̈ = 0, in the Jacobian's expression. Batchable.
    jacobian_dot_times_v,
    |_nv| [6],
    |m, d, f, pt, e, o| {
        o.copy_from_slice(kinematics::frame_jacobian_dot_times_v(m, d, f, pt, e)?.as_slice());
        Ok(())
    }
);

frame_motion_method!(
    /// J̇ (6, nv), the time derivative of the Jacobian matrix in the chosen expression. Batchable.
    jacobian_dot,
    |nv| [6, nv],
    |m, d, f, pt, e, o| kinematics::frame_jacobian_dot(m, d, f, pt, e, &mut row_major_view(o, 6, nv))
);

frame_motion_method!(
    /// Frame velocity J q̇ (6,) = [linear; angular] in the chosen expression. Batchable.
    frame_velocity,
    |_nv| [6],
    |m, d, f, pt, e, o| {
        o.copy_from_slice(kinematics::frame_velocity(m, d, f, pt, e)?.as_slice());
        Ok(())
    }
);
