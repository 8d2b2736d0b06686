//! Curved block edges: `arc` (circular arc through a point) and `polyLine`; straight `line`.

use crate::foam::mesh_io::Vec3;

const SMALL: f64 = 1.0e-15;
const VSMALL: f64 = 1.0e-300;

/// The geometry of one block edge between two block vertices (unscaled coordinates).
#[derive(Clone, Debug)]
pub enum EdgeCurve {
    Line { p0: Vec3, p1: Vec3 },
    Arc(Arc),
    PolyLine(PolyLine),
}

impl EdgeCurve {
    /// Point at parameter `lambda` in [0, 1].
    pub fn position(&self, lambda: f64) -> Vec3 {
        match self {
            EdgeCurve::Line { p0, p1 } => p0 + lambda * (p1 - p0),
            EdgeCurve::Arc(a) => a.position(lambda),
            EdgeCurve::PolyLine(p) => p.position(lambda),
        }
    }
}

/// `arcEdge`: circle through p1, p2, p3 (p1 = start, p3 = end), parameterised by angle.
#[derive(Clone, Debug)]
pub struct Arc {
    p1: Vec3,
    p3: Vec3,
    centre: Vec3,
    e1: Vec3,
    e2: Vec3,
    e3: Vec3,
    /// Degrees.
    angle: f64,
    radius: f64,
}

impl Arc {
    /// Arc from `p1` through `p2` to `p3`; `None` if the points are collinear.
    pub fn through(p1: Vec3, p2: Vec3, p3: Vec3) -> Option<Arc> {
        let a = p2 - p1;
        let b = p3 - p1;
        let asqr = a.dot(&a);
        let bsqr = b.dot(&b);
        let adotb = a.dot(&b);
        let denom = asqr * bsqr - adotb * adotb;
        if denom.abs() < VSMALL || !denom.is_finite() {
            return None;
        }
        let fact = 0.5 * (bsqr - adotb) / denom;
        let mut centre = 0.5 * a + fact * (a.cross(&b)).cross(&a);
        centre += p1;
        let r1 = p1 - centre;
        let r2 = p2 - centre;
        let r3 = p3 - centre;
        let c = (r3.dot(&r1) / (r3.norm() * r1.norm())).clamp(-1.0, 1.0);
        let mut angle = c.acos().to_degrees();
        if r1.cross(&r2).dot(&r1.cross(&r3)) < 0.0 {
            angle = 360.0 - angle;
        }
        let temp_axis = if angle <= 180.0 {
            let t = r1.cross(&r3);
            if t.norm() / (r1.norm() * r3.norm()) < 0.001 {
                r1.cross(&r2)
            } else {
                t
            }
        } else {
            r3.cross(&r1)
        };
        let radius = r3.norm();
        let e3 = temp_axis / temp_axis.norm();
        let d = r1 - r1.dot(&e3) * e3;
        let e1 = d / d.norm();
        let e2 = e3.cross(&e1);
        if !(e1.iter().chain(e2.iter()).chain(e3.iter())).all(|x| x.is_finite()) {
            return None;
        }
        Some(Arc {
            p1,
            p3,
            centre,
            e1,
            e2,
            e3,
            angle,
            radius,
        })
    }

    pub fn position(&self, lambda: f64) -> Vec3 {
        if lambda < SMALL {
            self.p1
        } else if lambda > 1.0 - SMALL {
            self.p3
        } else {
            let theta = (lambda * self.angle).to_radians();
            let _ = self.e3;
            self.centre + self.radius * theta.cos() * self.e1 + self.radius * theta.sin() * self.e2
        }
    }
}

/// `polyLine`: straight segments through the given points, parameterised by arc length.
#[derive(Clone, Debug)]
pub struct PolyLine {
    points: Vec<Vec3>,
    param: Vec<f64>,
}

impl PolyLine {
    /// `points` includes the start and end vertices.
    pub fn new(points: Vec<Vec3>) -> PolyLine {
        let mut param = vec![0.0; points.len()];
        if !param.is_empty() {
            for i in 1..param.len() {
                param[i] = param[i - 1] + (points[i] - points[i - 1]).norm();
            }
            let len = *param.last().unwrap_or(&0.0);
            let n = param.len();
            for p in param.iter_mut().take(n - 1).skip(1) {
                *p /= len;
            }
            if let Some(l) = param.last_mut() {
                *l = 1.0;
            }
        }
        PolyLine { points, param }
    }

    pub fn position(&self, mu: f64) -> Vec3 {
        let n = self.points.len();
        if mu < SMALL {
            return self.points[0];
        } else if mu > 1.0 - SMALL {
            return self.points[n - 1];
        }
        let mut seg = 1;
        while seg < n - 1 && self.param[seg] < mu {
            seg += 1;
        }
        seg -= 1;
        let lambda = (mu - self.param[seg]) / (self.param[seg + 1] - self.param[seg]);
        let p0 = self.points[seg];
        let p1 = self.points[seg + 1];
        if lambda <= 0.0 {
            p0
        } else if lambda >= 1.0 {
            p1
        } else {
            p0 + lambda * (p1 - p0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_circle() {
        let s = 0.5f64.sqrt();
        let a = Arc::through(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(s, s, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        )
        .unwrap();
        let p = a.position(0.5);
        assert!((p - Vec3::new(s, s, 0.0)).norm() < 1e-14);
        let p = a.position(1.0 / 3.0);
        assert!((p - Vec3::new(30f64.to_radians().cos(), 0.5, 0.0)).norm() < 1e-14);
        assert!(Arc::through(
            Vec3::zeros(),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0)
        )
        .is_none());
    }

    #[test]
    fn polyline_by_length() {
        let p = PolyLine::new(vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 3.0, 0.0),
        ]);
        assert!((p.position(0.125) - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert!((p.position(0.5) - Vec3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    }
}
