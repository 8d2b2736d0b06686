//! Regions of space used by the solid cloud (`config::cloud::Region`): the fill injection's
//! region and the region where gravity is switched off (the paper's dust layer). A region is a
//! box, a finite cylinder or a cellZone of the mesh.
//!
//! ```text
//! region { type box;      min (0 0 0); max (1 1 1); }
//! region { type cylinder; p1 (0 0 0); p2 (0 0 1); radius 0.1; }
//! region { type cellZone; zone dustLayer; }
//! ```

use crate::config::cloud::Region;
use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;
use rand::Rng;

impl Region {
    /// Volume of the geometric shape (box, cylinder); for a cellZone the zone's cell volumes.
    pub fn volume(&self, mesh: &TrackMesh) -> f64 {
        match self {
            Region::Box { min, max } => (max - min).iter().product(),
            Region::Cylinder { p1, p2, radius } => {
                std::f64::consts::PI * radius * radius * (p2 - p1).norm()
            }
            Region::CellZone { mask, .. } => mask
                .iter()
                .zip(&mesh.geom.cell_volumes)
                .filter(|(m, _)| **m)
                .map(|(_, v)| v)
                .sum(),
        }
    }

    /// A point uniformly distributed in the shape (box, cylinder). Not for cellZones (which are
    /// filled cell by cell).
    pub fn sample<R: Rng>(&self, rng: &mut R) -> Vec3 {
        match self {
            Region::Box { min, max } => Vec3::new(
                min.x + (max.x - min.x) * rng.gen::<f64>(),
                min.y + (max.y - min.y) * rng.gen::<f64>(),
                min.z + (max.z - min.z) * rng.gen::<f64>(),
            ),
            Region::Cylinder { p1, p2, radius } => {
                let a = p2 - p1;
                let ea = a / a.norm();
                // Two unit vectors perpendicular to the axis.
                let helper = if ea.x.abs() < 0.9 {
                    Vec3::x()
                } else {
                    Vec3::y()
                };
                let e1 = ea.cross(&helper).normalize();
                let e2 = ea.cross(&e1);
                let r = radius * rng.gen::<f64>().sqrt();
                let phi = std::f64::consts::TAU * rng.gen::<f64>();
                p1 + a * rng.gen::<f64>() + e1 * (r * phi.cos()) + e2 * (r * phi.sin())
            }
            Region::CellZone { .. } => Vec3::zeros(),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Region::Box { min, max } => format!(
                "box ({} {} {}) to ({} {} {})",
                min.x, min.y, min.z, max.x, max.y, max.z
            ),
            Region::Cylinder { p1, p2, radius } => format!(
                "cylinder ({} {} {}) to ({} {} {}) radius {radius}",
                p1.x, p1.y, p1.z, p2.x, p2.y, p2.z
            ),
            Region::CellZone { name, .. } => format!("cellZone {name}"),
        }
    }
}
