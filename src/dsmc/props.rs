//! constant/dsmcProperties in dsmcFoam v1912's schema, and the boundary data (`boundaryT`,
//! `boundaryU`) of the start time.

use super::inflow::{InflowFaces, NozzleInflow};
use super::models::{CollisionModel, SpeciesTable};
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::field_io::VolField;
use crate::foam::mesh_io::Vec3;
use crate::mesh::boundary::PatchKind;
use crate::mesh::track::TrackMesh;
use std::path::{Path, PathBuf};

/// `WallInteractionModel`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallModel {
    /// Diffuse re-emission at the wall temperature and velocity, full accommodation.
    MaxwellianThermal,
    /// Specular reflection.
    Specular,
    /// Diffuse with probability `diffuse_fraction`, specular otherwise.
    Mixed { diffuse_fraction: f64 },
}

pub const WALL_MODELS: &[&str] = &[
    "MaxwellianThermal",
    "SpecularReflection",
    "MixedDiffuseSpecular",
];
pub const INFLOW_MODELS: &[&str] = &["none", "FreeStream", "NozzleInflow"];

/// `InflowBoundaryModel FreeStream`: number densities by species on every `patch`-type patch
/// (dsmcFoam), or on those of the optional `patches (a b ..)` list (the other `patch` patches are
/// then outflow only).
#[derive(Clone, Debug)]
pub struct FreeStream {
    /// (species index, number density m^-3).
    pub densities: Vec<(usize, f64)>,
    /// `FreeStreamCoeffs/patches`: the inflow patches (name, where written); `None`: all.
    pub patches: Option<Vec<(String, Loc)>>,
}

/// Everything constant/dsmcProperties says.
#[derive(Clone, Debug)]
pub struct DsmcProperties {
    pub path: PathBuf,
    /// Real molecules per simulator (`nEquivalentParticles`).
    pub n_equivalent: f64,
    pub species: SpeciesTable,
    pub collision: CollisionModel,
    pub collision_name: String,
    /// `Tref` of the collision model's coefficients (VHS reference temperature), K.
    pub t_ref: Option<f64>,
    pub wall: WallModel,
    /// `InflowBoundaryModel FreeStream`.
    pub inflow: Option<FreeStream>,
    /// `InflowBoundaryModel NozzleInflow` (src/dsmc/inflow.rs).
    pub nozzle: Option<NozzleInflow>,
}

impl DsmcProperties {
    /// Read `constant/dsmcProperties` of a case; `None` when the file does not exist.
    pub fn read_case(root: &Path) -> Result<Option<DsmcProperties>> {
        let path = root.join("constant").join("dsmcProperties");
        if !path.is_file() && !path.with_extension("gz").is_file() {
            return Ok(None);
        }
        let d = Dict::read(&path)?;
        Self::from_dict(&d, &path).map(Some)
    }

    pub fn from_dict(d: &Dict, path: &Path) -> Result<DsmcProperties> {
        let n_equivalent: f64 = d.lookup("nEquivalentParticles")?;
        if !(n_equivalent > 0.0 && n_equivalent.is_finite()) {
            return Err(FoamError::at_key(
                &d.entry("nEquivalentParticles")?.key_loc,
                "nEquivalentParticles",
                format!("must be positive, not {n_equivalent}"),
            ));
        }
        let species = SpeciesTable::from_dict(d)?;
        let collision = CollisionModel::from_dict(d, &species)?;
        let collision_name = d
            .value("BinaryCollisionModel")?
            .as_word()
            .unwrap_or("")
            .to_string();
        let t_ref = match d.opt_sub_dict(&format!("{collision_name}Coeffs"))? {
            Some(c) => c.lookup_opt::<f64>("Tref")?,
            None => None,
        };
        let wall = match d.lookup_choice("WallInteractionModel", WALL_MODELS)? {
            "MaxwellianThermal" => WallModel::MaxwellianThermal,
            "SpecularReflection" => WallModel::Specular,
            _ => {
                let c = d.sub_dict("MixedDiffuseSpecularCoeffs")?;
                let f: f64 = c.lookup("diffuseFraction")?;
                if !(0.0..=1.0).contains(&f) {
                    return Err(FoamError::at_key(
                        &c.entry("diffuseFraction")?.key_loc,
                        "diffuseFraction",
                        format!("must be between 0 and 1, not {f}"),
                    ));
                }
                WallModel::Mixed {
                    diffuse_fraction: f,
                }
            }
        };
        let root = path
            .parent()
            .and_then(|c| c.parent())
            .unwrap_or_else(|| Path::new("."));
        let model = d.lookup_choice("InflowBoundaryModel", INFLOW_MODELS)?;
        let nozzle = match model {
            "NozzleInflow" => Some(NozzleInflow::from_dict(
                d.sub_dict("NozzleInflowCoeffs")?,
                &species,
                root,
            )?),
            _ => None,
        };
        let inflow = match model {
            "none" | "NozzleInflow" => None,
            _ => {
                let c = d.sub_dict("FreeStreamCoeffs")?;
                let nd = c.sub_dict("numberDensities")?;
                let mut densities = Vec::new();
                for e in &nd.entries {
                    let Some(i) = species.index_of(&e.key) else {
                        return Err(FoamError::at_key(
                            &e.key_loc,
                            &e.key,
                            format!(
                                "species '{}' of FreeStreamCoeffs/numberDensities is not in \
                                 typeIdList ({})",
                                e.key,
                                species
                                    .species
                                    .iter()
                                    .map(|s| s.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        ));
                    };
                    let n: f64 = nd.lookup(&e.key)?;
                    if !(n > 0.0 && n.is_finite()) {
                        return Err(FoamError::at_key(
                            &e.key_loc,
                            &e.key,
                            format!(
                                "the inflow number density of '{}' must be positive, not {n}",
                                e.key
                            ),
                        ));
                    }
                    densities.push((i, n));
                }
                if densities.is_empty() {
                    return Err(FoamError::at_key(
                        &nd.loc,
                        "numberDensities",
                        "FreeStream needs the number density of at least one species",
                    ));
                }
                let patches = match c.get("patches") {
                    None => None,
                    Some(_) => {
                        let v = c.value("patches")?;
                        let mut list = Vec::new();
                        for e in v.as_list().map_err(|e| e.with_key("patches"))?.iter() {
                            let w = e.as_word().map_err(|x| x.with_key("patches"))?;
                            list.push((w.to_string(), e.loc.clone()));
                        }
                        if list.is_empty() {
                            return Err(FoamError::at_key(
                                &v.loc,
                                "patches",
                                "an empty list: name the inflow patches, or leave `patches` out \
                                 for every `patch` patch (dsmcFoam), or use \
                                 `InflowBoundaryModel none`",
                            ));
                        }
                        Some(list)
                    }
                };
                Some(FreeStream { densities, patches })
            }
        };
        Ok(DsmcProperties {
            path: path.to_path_buf(),
            n_equivalent,
            species,
            collision,
            collision_name,
            t_ref,
            wall,
            inflow,
            nozzle,
        })
    }
}

/// Temperature and velocity of every boundary face of `wall` and `patch` patches (indexed by
/// boundary face, `face - nInternalFaces`), from `boundaryT` and `boundaryU`.
#[derive(Clone, Debug)]
pub struct BoundaryData {
    pub t: Vec<f64>,
    pub u: Vec<Vec3>,
    pub field_t: VolField,
    pub field_u: VolField,
    /// The inflow faces and their state ([`BoundaryData::with_inflow`]).
    pub inflow: InflowFaces,
}

impl BoundaryData {
    pub fn read(time_dir: &Path, mesh: &TrackMesh) -> Result<BoundaryData> {
        let pt = time_dir.join("boundaryT");
        let pu = time_dir.join("boundaryU");
        let ft = VolField::read(&pt)?;
        let fu = VolField::read(&pu)?;
        let n_int = mesh.mesh.n_internal_faces();
        let nb = mesh.mesh.n_faces() - n_int;
        let mut t = vec![0.0; nb];
        let mut u = vec![Vec3::zeros(); nb];
        for (pi, p) in mesh.mesh.patches.iter().enumerate() {
            let kind = &mesh.boundary.kinds[pi];
            if !matches!(kind, PatchKind::Wall | PatchKind::Outflow) {
                continue;
            }
            let vt = patch_values(&ft, &pt, &p.name, &p.in_groups, p.n_faces, 1)?;
            let vu = patch_values(&fu, &pu, &p.name, &p.in_groups, p.n_faces, 3)?;
            for i in 0..p.n_faces {
                let b = p.start_face + i - n_int;
                let ti = vt[i];
                if !(ti > 0.0 && ti.is_finite()) {
                    return Err(FoamError::file(
                        &pt,
                        format!(
                            "patch '{}': the boundary temperature must be positive, found {ti} \
                             (face {i})",
                            p.name
                        ),
                    ));
                }
                t[b] = ti;
                u[b] = Vec3::new(vu[3 * i], vu[3 * i + 1], vu[3 * i + 2]);
                // A wall can slide but not move through itself: re-emitted molecules would be
                // pushed back into it (diffuse walls add the wall velocity) and hit it for ever.
                if matches!(kind, PatchKind::Wall) {
                    let a = mesh.geom.face_areas[p.start_face + i];
                    let un = u[b].dot(&a) / a.norm();
                    if un.abs() > 1e-9 * u[b].norm().max(1.0) {
                        return Err(FoamError::file(
                            &pu,
                            format!(
                                "patch '{}' is a wall, but its velocity ({} {} {}) at face {i} \
                                 has a component {un:e} m/s along the face normal: a wall may \
                                 only slide (give it a tangential velocity, noSlip, or make the \
                                 patch a `patch` for inflow/outflow)",
                                p.name, u[b].x, u[b].y, u[b].z
                            ),
                        ));
                    }
                }
            }
        }
        Ok(BoundaryData {
            t,
            u,
            field_t: ft,
            field_u: fu,
            inflow: InflowFaces::default(),
        })
    }

    /// Resolve the inflow of `props` on the mesh (which faces inject, and their number
    /// densities, temperatures and velocities): errors for a patch that does not exist, profile
    /// lengths that do not match the patch, radii outside the table ...
    pub fn with_inflow(mut self, props: &DsmcProperties, mesh: &TrackMesh) -> Result<Self> {
        self.inflow = InflowFaces::resolve(props, mesh, &self.t, &self.u)?;
        Ok(self)
    }
}

fn patch_values(
    f: &VolField,
    path: &Path,
    patch: &str,
    groups: &[String],
    n: usize,
    ncomp: usize,
) -> Result<Vec<f64>> {
    let Some(pf) = f.patch_for(patch, groups) else {
        return Err(FoamError::file(
            path,
            format!("boundaryField has no entry for patch '{patch}'"),
        ));
    };
    if pf.patch_type() == Some("noSlip") {
        return Ok(vec![0.0; n * ncomp]);
    }
    let Some(v) = pf.value() else {
        return Err(FoamError::file(
            path,
            format!(
                "patch '{patch}' (type {}): a 'value' is needed on wall and patch patches",
                pf.patch_type().unwrap_or("?")
            ),
        ));
    };
    if v.kind.n_comp() != ncomp {
        return Err(FoamError::file(
            path,
            format!("patch '{patch}': value has the wrong number of components"),
        ));
    }
    if let Some(m) = v.n_elements() {
        if m != n {
            return Err(FoamError::file(
                path,
                format!("patch '{patch}': {m} values for {n} faces"),
            ));
        }
    }
    Ok(v.expand(n))
}
