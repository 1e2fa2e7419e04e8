//! The scene's poses as compiled outputs of the state: every position and rotation a frame of the
//! animation needs, evaluated from one tape per sample (no symbolic work per frame), and the samples
//! chosen for display.

use super::scene::{Scene, body_point};
use crate::Error;
use crate::dynamics::{Body, Eom};
use crate::integrate::Trajectory;
use crate::kinematics::{Frame, Point};
use crate::numeric::{Outputs, Parameters};
use crate::symbolic::Expr;

/// What one block of outputs is: where it starts in a sample's values, and how many it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Slot {
    pub start: usize,
    pub len: usize,
}

/// The outputs a scene needs, compiled, with the slots of each item.
pub(crate) struct PoseTape {
    pub outputs: Outputs,
    pub shapes: Vec<Slot>,
    pub lines: Vec<(Slot, Slot, Option<Slot>)>,
    pub trails: Vec<Slot>,
    pub frames: Vec<Slot>,
    pub markers: Vec<Slot>,
    pub ellipsoids: Vec<(Slot, Slot, Slot)>,
    pub gravity: Option<Slot>,
}

struct Builder<'a> {
    ground: &'a Frame,
    origin: &'a Point,
    exprs: Vec<(String, Expr)>,
}

impl Builder<'_> {
    fn push(&mut self, name: &str, es: impl IntoIterator<Item = Expr>) -> Slot {
        let start = self.exprs.len();
        for (k, e) in es.into_iter().enumerate() {
            self.exprs.push((format!("{name}[{k}]"), e));
        }
        Slot { start, len: self.exprs.len() - start }
    }

    fn position(&mut self, name: &str, p: &Point) -> Result<Slot, Error> {
        let r = p.pos_from(self.origin)?.components_in(self.ground)?;
        Ok(self.push(name, r))
    }

    /// The rotation whose columns are `frame`'s unit vectors in the ground's, rows first.
    fn rotation(&mut self, name: &str, frame: &Frame) -> Result<Slot, Error> {
        let dcm = frame.dcm(self.ground)?;
        let mut es = Vec::with_capacity(9);
        for i in 0..3 {
            for j in 0..3 {
                es.push(dcm[(j, i)].clone());
            }
        }
        Ok(self.push(name, es))
    }
}

impl PoseTape {
    /// Compiles every pose of `scene` over the layout of `eom`'s state derivative.
    pub(crate) fn new(eom: &Eom, scene: &Scene) -> Result<PoseTape, Error> {
        let mut b = Builder { ground: &scene.ground, origin: &scene.origin, exprs: Vec::new() };
        let mut shapes = Vec::new();
        for s in &scene.shapes {
            let p = b.position(&s.name, &s.point)?;
            let r = b.rotation(&s.name, &s.frame)?;
            debug_assert_eq!(p.start + 3, r.start);
            shapes.push(Slot { start: p.start, len: 12 });
        }
        let mut lines = Vec::new();
        for l in &scene.lines {
            let a = b.position(&l.name, &l.from)?;
            let c = b.position(&l.name, &l.to)?;
            let t = l.tension.as_ref().map(|e| b.push(&format!("{} tension", l.name), [e.clone()]));
            lines.push((a, c, t));
        }
        let mut trails = Vec::new();
        for t in &scene.trails {
            trails.push(b.position(&t.name, &t.point)?);
        }
        let mut frames = Vec::new();
        for (name, f, p) in &scene.frames {
            let a = b.position(name, p)?;
            b.rotation(name, f)?;
            frames.push(Slot { start: a.start, len: 12 });
        }
        let mut markers = Vec::new();
        for (name, p, _) in &scene.markers {
            markers.push(b.position(name, p)?);
        }
        let mut ellipsoids = Vec::new();
        for (i, _) in &scene.ellipsoids {
            let Body::Rigid(rb) = &scene.bodies[*i] else { continue };
            let p = b.position(&rb.name, &body_point(&scene.bodies[*i]))?;
            b.rotation(&rb.name, &rb.frame)?;
            let m = rb.inertia.to_matrix(&rb.frame)?;
            let inertia = b.push(&format!("{} inertia", rb.name), (0..9).map(|k| m[(k / 3, k % 3)].clone()));
            let mass = b.push(&format!("{} mass", rb.name), [rb.mass.clone()]);
            ellipsoids.push((Slot { start: p.start, len: 12 }, inertia, mass));
        }
        let gravity = match &scene.gravity {
            Some(g) => Some(b.push("gravity", g.components_in(&scene.ground)?)),
            None => None,
        };
        let outputs = Outputs::new(eom, &b.exprs)?;
        if outputs.n_accelerations() > 0 {
            return Err(Error::Scene {
                problem:
                    "a pose or tension depends on the speeds' rates; only the state, inputs and time may pose a scene"
                        .into(),
            });
        }
        Ok(PoseTape { outputs, shapes, lines, trails, frames, markers, ellipsoids, gravity })
    }

    /// The outputs at the samples `indices` of `traj`, one row per sample; `inputs(t, x)` gives the
    /// inputs there.
    pub(crate) fn eval(
        &self,
        traj: &Trajectory,
        indices: &[usize],
        p: &Parameters,
        inputs: &dyn Fn(f64, &[f64]) -> Vec<f64>,
    ) -> Result<Vec<f64>, Error> {
        let n = self.outputs.len();
        let mut ws = self.outputs.workspace();
        let mut out = vec![0.0; n * indices.len()];
        let t = traj.times();
        for (row, &i) in indices.iter().enumerate() {
            let x =
                traj.state(i).ok_or_else(|| Error::Scene { problem: format!("no sample {i} in the trajectory") })?;
            let r = inputs(t[i], x);
            self.outputs.eval(&mut ws, t[i], x, &r, p, &[], &mut out[row * n..(row + 1) * n])?;
        }
        Ok(out)
    }
}

/// The samples shown: all of them up to `max`, else evenly spaced ones (the first and last always),
/// so that a long run stays small on the page while the CSV keeps every sample.
pub(crate) fn display_samples(len: usize, max: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    if len <= max || max < 2 {
        return (0..len).collect();
    }
    let step = (len - 1).div_ceil(max - 1);
    let mut v: Vec<usize> = (0..len).step_by(step).collect();
    if *v.last().expect("nonempty") != len - 1 {
        v.push(len - 1);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_samples_keep_the_ends_and_stay_under_the_limit() {
        assert_eq!(display_samples(0, 10), Vec::<usize>::new());
        assert_eq!(display_samples(5, 10), vec![0, 1, 2, 3, 4]);
        let v = display_samples(10_001, 1_001);
        assert_eq!(v.first(), Some(&0));
        assert_eq!(v.last(), Some(&10_000));
        assert!(v.len() <= 1_002, "{}", v.len());
        assert!(v.windows(2).all(|w| w[1] > w[0]));
        let w = display_samples(1_234, 100);
        assert!(w.len() <= 101 && *w.last().unwrap() == 1_233);
    }
}
