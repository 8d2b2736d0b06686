//! A region dictionary (`regionFill`'s `region`, gravity's `excludeRegion`): a box, a finite
//! cylinder or a cellZone, checked against the mesh.

use super::{loc_of, FILE};
use crate::config::{Key, Kind, Section};
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;
use crate::mesh::track::TrackMesh;

keyword_enum! {
    /// A region's `type`.
    pub enum RegionType {
        Box = "box",
        Cylinder = "cylinder",
        CellZone = "cellZone",
    }
}

pub const REGION_TYPE: Key = Key::choice::<RegionType>("type", "the shape of the region");

pub const BOX_MIN: Key =
    Key::of("min", Kind::Vector, "m", "the lower corner").optional("required by box");

pub const BOX_MAX: Key = Key::of(
    "max",
    Kind::Vector,
    "m",
    "the upper corner (every component above min's)",
)
.optional("required by box");

pub const CYLINDER_P1: Key =
    Key::of("p1", Kind::Vector, "m", "one end of the axis").optional("required by cylinder");

pub const CYLINDER_P2: Key = Key::of(
    "p2",
    Kind::Vector,
    "m",
    "the other end of the axis (not p1)",
)
.optional("required by cylinder");

pub const CYLINDER_RADIUS: Key =
    Key::positive("radius", "m", "the radius").optional("required by cylinder");

pub const CELL_ZONE: Key = Key::of(
    "zone",
    Kind::Text,
    "",
    "the cellZone (constant/polyMesh/cellZones)",
)
.optional("required by cellZone");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "<...>/region, subModels/particleForces/gravity/excludeRegion",
    doc: "A region (`solid/region.rs`): a box, a finite cylinder or a cellZone. A region that \
              holds no cell centre of the mesh (no cell, for a cellZone) is an error.",
    keys: &[
        REGION_TYPE,
        BOX_MIN,
        BOX_MAX,
        CYLINDER_P1,
        CYLINDER_P2,
        CYLINDER_RADIUS,
        CELL_ZONE,
    ],
}];

/// A region of space: the fill injection's region and the region where gravity is switched off
/// (the paper's dust layer).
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

impl Region {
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
}

/// A region dictionary; a region that holds no cell centre of the mesh (box, cylinder) or no
/// cell (cellZone) is an error naming the dictionary.
pub fn read_region(d: &Dict, mesh: &TrackMesh) -> Result<Region> {
    let kind = REGION_TYPE.choice_of::<RegionType>(d)?;
    let r = match kind {
        RegionType::Box => read_box(d)?,
        RegionType::Cylinder => read_cylinder(d)?,
        RegionType::CellZone => read_cell_zone(d, mesh)?,
    };
    if r.count_cells(mesh) == 0 {
        return Err(FoamError::at_key(
            &d.loc,
            REGION_TYPE.name,
            format!(
                "the {kind} region contains no cell {} of the mesh",
                if kind == RegionType::CellZone {
                    ""
                } else {
                    "centre"
                }
            ),
        ));
    }
    Ok(r)
}

pub(super) fn read_box(d: &Dict) -> Result<Region> {
    let min = BOX_MIN.vector(d)?;
    let max = BOX_MAX.vector(d)?;
    if (0..3).any(|k| max[k] <= min[k]) {
        return Err(FoamError::at_key(
            &loc_of(d, &BOX_MAX)?,
            BOX_MAX.name,
            format!(
                "every component of max must exceed that of min ({} {} {})",
                min.x, min.y, min.z
            ),
        ));
    }
    Ok(Region::Box { min, max })
}

pub(super) fn read_cylinder(d: &Dict) -> Result<Region> {
    let p1 = CYLINDER_P1.vector(d)?;
    let p2 = CYLINDER_P2.vector(d)?;
    let radius: f64 = CYLINDER_RADIUS.value(d)?;
    if radius.is_nan() || radius <= 0.0 || !radius.is_finite() {
        return Err(FoamError::at_key(
            &loc_of(d, &CYLINDER_RADIUS)?,
            CYLINDER_RADIUS.name,
            format!("the radius must be positive, found {radius}"),
        ));
    }
    if (p2 - p1).norm() == 0.0 {
        return Err(FoamError::at_key(
            &loc_of(d, &CYLINDER_P2)?,
            CYLINDER_P2.name,
            "p2 must differ from p1 (the cylinder axis)",
        ));
    }
    Ok(Region::Cylinder { p1, p2, radius })
}

pub(super) fn read_cell_zone(d: &Dict, mesh: &TrackMesh) -> Result<Region> {
    let name: String = CELL_ZONE.value(d)?;
    let zones = &mesh.mesh.cell_zones;
    let z = zones.iter().find(|z| z.name == name).ok_or_else(|| {
        let names: Vec<&str> = zones.iter().map(|z| z.name.as_str()).collect();
        FoamError::at_key(
            &loc_of(d, &CELL_ZONE).unwrap_or(d.loc.clone()),
            CELL_ZONE.name,
            format!(
                "no cellZone '{name}' in constant/polyMesh/cellZones; zones: {}",
                if names.is_empty() {
                    "(none)".to_string()
                } else {
                    names.join(", ")
                }
            ),
        )
    })?;
    let mut mask = vec![false; mesh.n_cells()];
    for &c in &z.labels {
        if let Some(m) = mask.get_mut(c as usize) {
            *m = true;
        }
    }
    Ok(Region::CellZone { name, mask })
}
