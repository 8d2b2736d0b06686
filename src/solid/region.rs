//! Regions of space used by the solid cloud: the fill injection's region and the region where
//! gravity is switched off (the paper's dust layer). A region is a box, a finite cylinder or a
//! cellZone of the mesh.
//!
//! ```text
//! region { type box;      min (0 0 0); max (1 1 1); }
//! region { type cylinder; p1 (0 0 0); p2 (0 0 1); radius 0.1; }
//! region { type cellZone; zone dustLayer; }
//! ```

use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, FoamError, Result};
use crate::mesh::track::TrackMesh;
use rand::Rng;

/// A region of space.
#[derive(Clone, Debug)]
pub enum Region {
    Box {
        min: Vec3,
        max: Vec3,
    },
    Cylinder {
        p1: Vec3,
        p2: Vec3,
        radius: f64,
    },
    /// The cells of a cellZone (`mask[c]` true inside).
    CellZone {
        name: String,
        mask: Vec<bool>,
    },
}

pub const REGION_TYPES: &[&str] = &["box", "cylinder", "cellZone"];

fn vec3(d: &Dict, key: &str) -> Result<Vec3> {
    let v: [f64; 3] = d.lookup(key)?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

impl Region {
    /// Read a region dictionary; a region that holds no cell centre of the mesh (box, cylinder)
    /// or no cell (cellZone) is an error naming the dictionary.
    pub fn from_dict(d: &Dict, mesh: &TrackMesh) -> Result<Region> {
        let kind = d.lookup_choice("type", REGION_TYPES)?;
        let r =
            match kind {
                "box" => {
                    let min = vec3(d, "min")?;
                    let max = vec3(d, "max")?;
                    if (0..3).any(|k| max[k] <= min[k]) {
                        return Err(FoamError::at_key(
                            &d.value("max")?.loc,
                            "max",
                            format!(
                                "every component of max must exceed that of min ({} {} {})",
                                min.x, min.y, min.z
                            ),
                        ));
                    }
                    Region::Box { min, max }
                }
                "cylinder" => {
                    let p1 = vec3(d, "p1")?;
                    let p2 = vec3(d, "p2")?;
                    let radius: f64 = d.lookup("radius")?;
                    if radius.is_nan() || radius <= 0.0 || !radius.is_finite() {
                        return Err(FoamError::at_key(
                            &d.value("radius")?.loc,
                            "radius",
                            format!("the radius must be positive, found {radius}"),
                        ));
                    }
                    if (p2 - p1).norm() == 0.0 {
                        return Err(FoamError::at_key(
                            &d.value("p2")?.loc,
                            "p2",
                            "p2 must differ from p1 (the cylinder axis)",
                        ));
                    }
                    Region::Cylinder { p1, p2, radius }
                }
                _ => {
                    let name: String = d.lookup("zone")?;
                    let zones = &mesh.mesh.cell_zones;
                    let z =
                        zones.iter().find(|z| z.name == name).ok_or_else(|| {
                            let names: Vec<&str> = zones.iter().map(|z| z.name.as_str()).collect();
                            FoamError::at_key(
                                &d.value("zone")
                                    .map(|v| v.loc.clone())
                                    .unwrap_or(d.loc.clone()),
                                "zone",
                                format!(
                            "no cellZone '{name}' in constant/polyMesh/cellZones; zones: {}",
                            if names.is_empty() { "(none)".to_string() } else { names.join(", ") }
                        ),
                            )
                        })?;
                    let mut mask = vec![false; mesh.n_cells()];
                    for &c in &z.labels {
                        if let Some(m) = mask.get_mut(c as usize) {
                            *m = true;
                        }
                    }
                    Region::CellZone { name, mask }
                }
            };
        let n = r.count_cells(mesh);
        if n == 0 {
            return Err(FoamError::at_key(
                &d.loc,
                "type",
                format!(
                    "the {kind} region contains no cell {} of the mesh",
                    if kind == "cellZone" { "" } else { "centre" }
                ),
            ));
        }
        Ok(r)
    }

    /// Whether the point `x` in cell `cell` lies in the region.
    #[inline]
    pub fn contains(&self, x: &Vec3, cell: usize) -> bool {
        match self {
            Region::Box { min, max } => (0..3).all(|k| x[k] >= min[k] && x[k] <= max[k]),
            Region::Cylinder { p1, p2, radius } => {
                let a = p2 - p1;
                let l2 = a.norm_squared();
                let t = (x - p1).dot(&a) / l2;
                if !(0.0..=1.0).contains(&t) {
                    return false;
                }
                let r = (x - p1) - a * t;
                r.norm_squared() <= radius * radius
            }
            Region::CellZone { mask, .. } => mask.get(cell).copied().unwrap_or(false),
        }
    }

    /// Cells whose centre lies in the region (cellZone: its cells).
    pub fn count_cells(&self, mesh: &TrackMesh) -> usize {
        (0..mesh.n_cells())
            .filter(|&c| self.contains(&mesh.geom.cell_centres[c], c))
            .count()
    }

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
