//! The boundary entries of each patch as Debian's blockMesh writes them: what a v1912 `polyPatch`
//! of the given type reads from its dictionary and writes back (`inGroups` with the type's own
//! group, coupled-patch settings, mapped-patch settings, or every entry for types blockMesh does
//! not know, as `genericPolyPatch` does).

use crate::foam::dict::{Dict, EntryKind, Value, ValueKind};
use crate::foam::error::{FoamError, Result};
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::Patch;

/// Types whose patch adds its own type name to `inGroups` (constraint types and mapped ones).
const SELF_GROUP: &[&str] = &[
    "empty",
    "symmetry",
    "symmetryPlane",
    "wedge",
    "cyclic",
    "cyclicSlip",
    "cyclicAMI",
    "processor",
    "processorCyclic",
    "nonuniformTransformCyclic",
    "mappedPatch",
];

/// Patch types Debian's blockMesh knows; any other type is written back generically.
const SIMPLE: &[&str] = &[
    "patch",
    "wall",
    "empty",
    "symmetry",
    "symmetryPlane",
    "wedge",
];
const COUPLED: &[&str] = &["cyclic", "cyclicAMI", "cyclicPeriodicAMI"];
const KNOWN_UNSUPPORTED: &[&str] = &[
    "cyclicSlip",
    "cyclicACMI",
    "nonuniformTransformCyclic",
    "processor",
    "processorCyclic",
    "mappedWall",
    "mappedField",
    "regionCoupledWall",
    "regionCoupled",
];
const TRANSFORMS: &[&str] = &[
    "unknown",
    "rotational",
    "translational",
    "coincidentFullMatch",
    "noOrdering",
];

pub fn is_cyclic(ty: &str) -> bool {
    ty == "cyclic"
}

fn scalar_text(x: f64, precision: usize) -> String {
    fmt_scalar(x, precision)
}

fn vector_text(v: [f64; 3], precision: usize) -> String {
    format!(
        "({} {} {})",
        scalar_text(v[0], precision),
        scalar_text(v[1], precision),
        scalar_text(v[2], precision)
    )
}

/// A value written back as OpenFOAM writes a token stream (tokens separated by spaces).
fn tokens_text(v: &Value, precision: usize, out: &mut Vec<String>) {
    match &v.kind {
        ValueKind::Word(w) => out.push(w.clone()),
        ValueKind::Str(s) => out.push(format!("\"{s}\"")),
        ValueKind::Int(i) => out.push(i.to_string()),
        ValueKind::Float(x) => out.push(scalar_text(*x, precision)),
        ValueKind::Dimensions(d) => out.push(format!(
            "[{}]",
            d.iter()
                .map(|x| scalar_text(*x, precision))
                .collect::<Vec<_>>()
                .join(" ")
        )),
        ValueKind::Dict(d) => {
            out.push("{".into());
            for e in &d.entries {
                out.push(e.key.clone());
                if let EntryKind::Value(vs) = &e.kind {
                    for x in vs {
                        tokens_text(x, precision, out);
                    }
                }
                out.push(";".into());
            }
            out.push("}".into());
        }
        _ => {
            out.push("(".into());
            if let Ok(l) = v.as_list() {
                for x in l.iter() {
                    tokens_text(x, precision, out);
                }
            }
            out.push(")".into());
        }
    }
}

fn entry_text(d: &Dict, key: &str, precision: usize) -> Option<String> {
    match &d.get(key)?.kind {
        EntryKind::Value(vs) => {
            let mut t = Vec::new();
            for v in vs {
                tokens_text(v, precision, &mut t);
            }
            Some(t.join(" "))
        }
        EntryKind::Dict(_) => None,
    }
}

/// What a patch is made from.
pub struct PatchIn<'a> {
    pub name: &'a str,
    pub ty: &'a str,
    /// The patch's dictionary (None for old-style patches and for default patches, which OpenFOAM
    /// creates from name and type only).
    pub dict: Option<&'a Dict>,
    /// Old-style `patches ( cyclic name nbr (...) )` neighbour.
    pub old_neighbour: Option<&'a str>,
    pub loc: &'a crate::foam::error::Loc,
}

/// Build the written patch with its size and start.
pub fn make_patch(
    pin: &PatchIn,
    n_faces: usize,
    start_face: usize,
    precision: usize,
) -> Result<Patch> {
    let PatchIn { name, ty, loc, .. } = *pin;
    let (in_groups, physical_type) = groups(pin)?;
    let mut p = Patch {
        name: name.to_string(),
        patch_type: ty.to_string(),
        n_faces,
        start_face,
        in_groups,
        physical_type,
        neighbour_patch: None,
        extra: Vec::new(),
    };
    if SIMPLE.contains(&ty) {
        return Ok(p);
    }
    if KNOWN_UNSUPPORTED.contains(&ty) {
        return Err(FoamError::at_key(
            loc,
            "type",
            format!(
                "patch '{name}': type '{ty}' is not supported by rarefoam blockMesh; supported: {}, {}, mappedPatch, or a type unknown to blockMesh (written back as given)",
                SIMPLE.join(", "),
                COUPLED.join(", ")
            ),
        ));
    }
    let empty = Dict::new(loc.clone());
    let d = pin.dict.unwrap_or(&empty);
    if COUPLED.contains(&ty) {
        coupled_entries(&mut p, d, pin, precision)?;
    } else if ty == "mappedPatch" {
        mapped_entries(&mut p, d, pin, precision)?;
    } else {
        generic_entries(&mut p, d, pin, precision)?;
    }
    Ok(p)
}

/// `inGroups` (the dictionary's, then the type for wall and constraint types) and
/// `physicalType`.
fn groups(pin: &PatchIn) -> Result<(Vec<String>, Option<String>)> {
    let mut in_groups: Vec<String> = Vec::new();
    let mut physical_type = None;
    if let Some(d) = pin.dict {
        if d.contains("inGroups") {
            let v = d.value("inGroups").map_err(|e| e.with_key("inGroups"))?;
            for w in v.as_list().map_err(|e| e.with_key("inGroups"))?.iter() {
                let w = w.as_text().map_err(|e| e.with_key("inGroups"))?.to_string();
                if !in_groups.contains(&w) {
                    in_groups.push(w);
                }
            }
        }
        physical_type = d.lookup_opt::<String>("physicalType")?;
    }
    let ty = pin.ty;
    if ty == "wall" || SELF_GROUP.contains(&ty) {
        let g = ty.to_string();
        if !in_groups.contains(&g) {
            in_groups.push(g);
        }
    }
    Ok((in_groups, physical_type))
}

/// The entries of a coupled patch (`cyclic`, `cyclicAMI` ...): match tolerance, transform and
/// its settings, neighbour patch, couple group.
fn coupled_entries(p: &mut Patch, d: &Dict, pin: &PatchIn, precision: usize) -> Result<()> {
    let PatchIn {
        name,
        ty,
        old_neighbour,
        loc,
        ..
    } = *pin;
    let tol = d.lookup_opt::<f64>("matchTolerance")?.unwrap_or(1e-4);
    p.extra
        .push(("matchTolerance".into(), scalar_text(tol, precision)));
    let transform = if d.contains("transform") {
        d.lookup_choice("transform", TRANSFORMS)?.to_string()
    } else {
        "unknown".to_string()
    };
    p.extra.push(("transform".into(), transform.clone()));
    let nbr = match d.lookup_opt::<String>("neighbourPatch")? {
        Some(n) => Some(n),
        None => old_neighbour.map(str::to_string),
    };
    if nbr.is_none() {
        return Err(FoamError::at_key(
            loc,
            "neighbourPatch",
            format!("patch '{name}' of type {ty}: neighbourPatch is required"),
        ));
    }
    p.neighbour_patch = nbr;
    if let Some(g) = d.lookup_opt::<String>("coupleGroup")? {
        p.extra.push(("coupleGroup".into(), g));
    }
    match transform.as_str() {
        "rotational" => {
            let axis = d.lookup::<[f64; 3]>("rotationAxis")?;
            let centre = d.lookup::<[f64; 3]>("rotationCentre")?;
            p.extra
                .push(("rotationAxis".into(), vector_text(axis, precision)));
            p.extra
                .push(("rotationCentre".into(), vector_text(centre, precision)));
            if let Some(a) = d.lookup_opt::<f64>("rotationAngle")? {
                p.extra
                    .push(("rotationAngle".into(), scalar_text(a, precision)));
            }
        }
        "translational" => {
            let s = d.lookup::<[f64; 3]>("separationVector")?;
            p.extra
                .push(("separationVector".into(), vector_text(s, precision)));
        }
        _ => {}
    }
    if ty == "cyclicPeriodicAMI" {
        let pp = d.lookup::<String>("periodicPatch")?;
        p.extra.push(("periodicPatch".into(), pp));
    }
    Ok(())
}

/// The entries of a `mappedPatch`: sample mode, region and patch, couple group, offset.
fn mapped_entries(p: &mut Patch, d: &Dict, pin: &PatchIn, precision: usize) -> Result<()> {
    let PatchIn { name, loc, .. } = *pin;
    let mode = d
        .lookup_choice(
            "sampleMode",
            &[
                "nearestCell",
                "nearestPatchFace",
                "nearestPatchFaceAMI",
                "nearestPatchPoint",
                "nearestFace",
                "nearestOnlyCell",
            ],
        )?
        .to_string();
    p.extra.push(("sampleMode".into(), mode.clone()));
    if let Some(r) = d.lookup_opt::<String>("sampleRegion")? {
        p.extra.push(("sampleRegion".into(), r));
    }
    if let Some(s) = d.lookup_opt::<String>("samplePatch")? {
        p.extra.push(("samplePatch".into(), s));
    }
    if let Some(g) = d.lookup_opt::<String>("coupleGroup")? {
        p.extra.push(("coupleGroup".into(), g));
    }
    let offset_mode = if d.contains("offsetMode") {
        d.lookup_choice("offsetMode", &["uniform", "nonuniform", "normal"])?
            .to_string()
    } else if d.contains("distance") {
        "normal".to_string()
    } else {
        "uniform".to_string()
    };
    match offset_mode.as_str() {
        "uniform" => {
            let off = d.lookup_opt::<[f64; 3]>("offset")?.unwrap_or([0.0; 3]);
            let collocated =
                off == [0.0; 3] && (mode == "nearestPatchFace" || mode == "nearestPatchFaceAMI");
            if !collocated {
                p.extra.push(("offsetMode".into(), "uniform".into()));
                p.extra.push(("offset".into(), vector_text(off, precision)));
            }
        }
        "normal" => {
            let dist = d.lookup::<f64>("distance")?;
            p.extra.push(("offsetMode".into(), "normal".into()));
            p.extra
                .push(("distance".into(), scalar_text(dist, precision)));
        }
        _ => {
            return Err(FoamError::at_key(
                loc,
                "offsetMode",
                format!(
                    "patch '{name}': offsetMode nonuniform is not supported by rarefoam blockMesh"
                ),
            ))
        }
    }
    Ok(())
}

/// A type Debian's blockMesh does not know: genericPolyPatch writes every other entry back.
fn generic_entries(p: &mut Patch, d: &Dict, pin: &PatchIn, precision: usize) -> Result<()> {
    let PatchIn { name, ty, loc, .. } = *pin;
    // Debian accepts it silently; a typo (`patchy`) would then surface only in the solver, so say so.
    eprintln!(
        "rarefoam blockMesh: warning: {}: patch '{name}' has type '{ty}', which is not one of {}; \
         it is written back as given (as OpenFOAM's genericPatch does)",
        loc,
        [SIMPLE, COUPLED].concat().join(", ")
    );
    for e in &d.entries {
        if matches!(
            e.key.as_str(),
            "type" | "nFaces" | "startFace" | "physicalType" | "inGroups"
        ) {
            continue;
        }
        match entry_text(d, &e.key, precision) {
            Some(t) => p.extra.push((e.key.clone(), t)),
            None => {
                return Err(FoamError::at_key(
                    &e.key_loc,
                    &e.key,
                    format!("patch '{name}' of type '{ty}' (unknown to blockMesh): sub-dictionary entries cannot be written back"),
                ))
            }
        }
    }
    Ok(())
}
