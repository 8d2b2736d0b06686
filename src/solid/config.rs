//! `constant/kinematicCloudProperties`, in MPPICFoam's schema, read into a typed configuration.
//!
//! The layout is OpenFOAM v1912's (see the MPPICFoam tutorials): `solution { active; coupled;
//! transient; cellValueSourceCorrection; interpolationSchemes; averagingMethod;
//! integrationSchemes; sourceTerms }`, `constantProperties { rho0; T0; Cp0; alphaMax }` and
//! `subModels { particleForces; injectionModels; dispersionModel; patchInteractionModel;
//! heatTransferModel; surfaceFilmModel; stochasticCollisionModel; packingModel; dampingModel;
//! isotropyModel ... }`. The MPPIC entries (`packingModel`, `dampingModel`, `isotropyModel`,
//! `averagingMethod` and their coefficient dictionaries) are read by `crate::solid::mppic`.
//!
//! rarefoam's gas is DSMC, not a continuum: the models of OpenFOAM that need a continuum carrier
//! gas (drag correlations in Reynolds number, lift, pressure gradient, virtual mass, turbulent
//! dispersion, Ranz-Marshall heat transfer, films) are refused with a message that says why and
//! what to use instead (`freeMolecularDrag`, `heatTransferModel freeMolecular`).

use super::distribution::SizeDistribution;
use super::region::Region;
pub use crate::config::cloud::{
    CouplingScheme, HeatTransfer, PatchInteraction, TransitionCorrection,
};
use crate::config::Keyword as _;
use crate::foam::dict::regex_match;
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, EntryKind, FoamError, Result, ValueKind};
use crate::mesh::boundary::PatchKind;
use crate::mesh::track::TrackMesh;
use std::path::{Path, PathBuf};

/// Particle forces that need a continuum carrier gas, and why.
const CONTINUUM_FORCES: &[(&str, &str)] = &[
    (
        "ErgunWenYuDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "WenYuDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "PlessisMasliyahDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "sphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "nonSphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "distortedSphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "SaffmanMeiLiftForce",
        "the vorticity of a continuum carrier velocity field",
    ),
    (
        "TomiyamaLift",
        "the vorticity of a continuum carrier velocity field",
    ),
    (
        "pressureGradient",
        "the pressure gradient of a continuum carrier gas",
    ),
    ("virtualMass", "the added mass of a continuum carrier gas"),
];

pub const FORCES: &[&str] = &["gravity", "freeMolecularDrag"];
pub const INJECTION_MODELS: &[&str] = &["manualInjection", "regionFill"];
pub const WALL_TYPES: &[&str] = &["rebound", "stick", "escape"];
pub const COLLISION_MODELS: &[&str] = &["none", "stochasticHardSphere"];

/// Gravity on the parcels, optionally switched off inside a region (the paper's dust layer).
#[derive(Clone, Debug)]
pub struct Gravity {
    pub g: Vec3,
    pub exclude: Option<Region>,
}

/// The gas-parcel momentum and heat model (Gallis et al. 2001), physics.md 1.1-1.5.
#[derive(Clone, Debug)]
pub struct FreeMolecularDrag {
    /// Fraction of molecules reflected specularly, epsilon.
    pub specular_fraction: f64,
    /// Thermal accommodation of the diffusely reflected molecules, alpha.
    pub accommodation: f64,
    pub coupling: CouplingScheme,
    pub transition: TransitionCorrection,
    /// Where `freeMolecularDrag` is written (for messages).
    pub key: crate::foam::error::Loc,
}

/// How many grains a region fill puts in.
#[derive(Clone, Copy, Debug)]
pub enum FillAmount {
    /// Grains per m3.
    NumberDensity(f64),
    /// Solid volume fraction.
    VolumeFraction(f64),
}

#[derive(Clone, Debug)]
pub enum InjectionKind {
    /// `manualInjection`: one parcel at each point of the positions file.
    Manual {
        file: PathBuf,
        positions: Vec<Vec3>,
        /// OpenFOAM's `ignoreOutOfBounds`: drop the points outside the mesh instead of failing.
        ignore_out_of_bounds: bool,
        /// Line of the file where the list of points opens (for messages).
        list_line: u32,
    },
    /// `regionFill`: random positions in a region at a number density or volume fraction.
    Region { region: Region, amount: FillAmount },
}

#[derive(Clone, Debug)]
pub struct Injection {
    pub name: String,
    pub kind: InjectionKind,
    /// Start of injection, s.
    pub soi: f64,
    /// Grains per parcel (`parcelBasisType fixed`).
    pub n_particle: f64,
    pub u0: Vec3,
    pub size: SizeDistribution,
}

/// What a boundary patch does to a parcel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallAction {
    /// Normal restitution e and tangential friction mu (OpenFOAM's localInteraction rebound:
    /// `U -= (1 + e) Un n` when moving into the wall, then `U -= mu Ut`).
    Rebound {
        e: f64,
        mu: f64,
    },
    Stick,
    Escape,
}

/// Stochastic solid-solid collisions (physics.md 3.2).
#[derive(Clone, Copy, Debug)]
pub struct StochasticCollisions {
    /// Restitution coefficient of the relative speed.
    pub e: f64,
    /// Relative speed used to initialise the per-cell (sigma c_r)max, m/s.
    pub initial_relative_speed: f64,
}

/// The whole cloud configuration.
#[derive(Clone, Debug)]
pub struct CloudConfig {
    /// The cloud name (`kinematicCloud` for `kinematicCloudProperties`).
    pub name: String,
    pub path: PathBuf,
    /// The file as read (for the MPPIC models).
    pub dict: Dict,
    pub active: bool,
    pub coupled: bool,
    pub rho0: f64,
    pub t0: Option<f64>,
    pub cp0: Option<f64>,
    pub gravity: Option<Gravity>,
    pub drag: Option<FreeMolecularDrag>,
    pub heat_transfer: HeatTransfer,
    pub injections: Vec<Injection>,
    /// One action per mesh patch (walls and outflow patches; `None` for the others).
    pub walls: Vec<Option<WallAction>>,
    pub patch_interaction: PatchInteraction,
    pub collisions: Option<StochasticCollisions>,
    /// Settings read but not used by a DSMC gas, for the log.
    pub notes: Vec<String>,
}

fn positive(d: &Dict, key: &str, what: &str) -> Result<f64> {
    d.lookup_positive(key, what)
}

fn unit_interval(d: &Dict, key: &str, what: &str) -> Result<f64> {
    d.lookup_closed(key, 0.0, 1.0, what)
}

fn vec3(d: &Dict, key: &str) -> Result<Vec3> {
    let v: [f64; 3] = d.lookup(key)?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// Read `constant/g` (`value (gx gy gz);`).
pub fn read_g(constant: &Path) -> Result<Vec3> {
    read_g_for(
        constant,
        "particleForces has 'gravity' without a value and there is no constant/g: give 'gravity \
         { value (gx gy gz); }' or write constant/g",
    )
}

/// Read `constant/g`; `missing` is the error when there is none (what needs it and what to do).
pub fn read_g_for(constant: &Path, missing: &str) -> Result<Vec3> {
    let p = constant.join("g");
    if !p.is_file() && !p.with_extension("gz").is_file() {
        return Err(FoamError::file(&p, missing));
    }
    let d = Dict::read(&p)?;
    vec3(&d, "value")
}

/// The 2-D axisymmetric mode (x the axis, y the radius): only a force along the axis is the same
/// on every meridional plane; a y or z component would be a force towards one side of the axis,
/// not axisymmetric (the tracker rotates each parcel back to its own meridional plane, where "y"
/// is the local radius). `d` is the `gravity` dictionary when the value may be written there
/// (else it is constant/g's): the error points at the value.
pub fn check_axial_gravity(
    mesh: &TrackMesh,
    g: &Vec3,
    constant: &Path,
    d: Option<&Dict>,
) -> Result<()> {
    if mesh.axi.is_none() || (g.y == 0.0 && g.z == 0.0) {
        return Ok(());
    }
    Err(FoamError::at_key(
        &g_loc(constant, d)?,
        "value",
        format!(
            "gravity ({} {} {}) has a radial component, but in the 2-D axisymmetric mode \
             (constant/axisymmetricProperties; x the axis, y the radius) only a body force along \
             the axis (x) is axisymmetric: a y or z component would pull every meridional plane \
             towards one side. Give (gx 0 0), or run a 3-D mesh",
            g.x, g.y, g.z
        ),
    ))
}

/// The location of the gravity value: `value` in `constant/g` (or in the `gravity` dictionary).
fn g_loc(constant: &Path, d: Option<&Dict>) -> Result<crate::foam::Loc> {
    match d {
        Some(d) if d.contains("value") => Ok(d.value("value")?.loc.clone()),
        _ => Ok(Dict::read(&constant.join("g"))?.value("value")?.loc.clone()),
    }
}

impl CloudConfig {
    /// Read `<constant>/<name>Properties`.
    pub fn read(constant: &Path, name: &str, mesh: &TrackMesh) -> Result<CloudConfig> {
        let path = constant.join(format!("{name}Properties"));
        let dict = Dict::read(&path)?;
        Self::from_dict(dict, &path, constant, name, mesh)
    }

    pub fn from_dict(
        dict: Dict,
        path: &Path,
        constant: &Path,
        name: &str,
        mesh: &TrackMesh,
    ) -> Result<CloudConfig> {
        let mut notes = Vec::new();
        let sol = dict.sub_dict("solution")?;
        let active: bool = sol.lookup("active")?;
        let coupled: bool = sol.lookup("coupled")?;
        let transient: bool = sol.lookup("transient")?;
        if !transient {
            return Err(FoamError::at_key(
                &sol.value("transient")?.loc,
                "transient",
                "a steady-state cloud needs a steady continuum carrier flow; rarefoam's DSMC gas \
                 is transient: set 'transient yes'",
            ));
        }
        if let Some(e) = sol.get("cellValueSourceCorrection") {
            let on: bool = sol.lookup("cellValueSourceCorrection")?;
            if on {
                notes.push(format!(
                    "{}: cellValueSourceCorrection corrects continuum carrier cell values; the \
                     DSMC gas is coupled through its simulators, so it has no effect",
                    e.key_loc
                ));
            }
        }
        for key in ["interpolationSchemes", "sourceTerms"] {
            if let Some(e) = sol.get(key) {
                notes.push(format!(
                    "{}: solution/{key} concerns a continuum carrier gas and is not used: the \
                     gas-parcel coupling sums over the DSMC simulators of the parcel's cell",
                    e.key_loc
                ));
            }
        }
        if let Some(is) = sol.opt_sub_dict("integrationSchemes")? {
            for key in ["U", "T"] {
                if is.contains(key) {
                    is.lookup_choice(key, &["Euler", "analytical"])?;
                }
            }
            notes.push(
                "integrationSchemes: the drag and heat equations are integrated with the exact \
                 exponential relaxation over the step (stable for any time step)"
                    .into(),
            );
        }

        let cp = dict.sub_dict("constantProperties")?;
        let rho0 = positive(cp, "rho0", "the grain density rho0")?;
        let t0 = if cp.contains("T0") {
            Some(positive(cp, "T0", "the initial temperature T0")?)
        } else {
            None
        };
        let cp0 = if cp.contains("Cp0") {
            Some(positive(cp, "Cp0", "the specific heat Cp0")?)
        } else {
            None
        };

        let sm = dict.sub_dict("subModels")?;
        // Particle forces.
        let mut gravity = None;
        let mut drag = None;
        if let Some(pf) = sm.opt_sub_dict("particleForces")? {
            for e in &pf.entries {
                if let Some((_, why)) = CONTINUUM_FORCES.iter().find(|(k, _)| *k == e.key) {
                    return Err(FoamError::at_key(
                        &e.key_loc,
                        &e.key,
                        format!(
                            "this force needs {why}, and rarefoam's gas is DSMC (rarefied, no \
                             continuum fields): use 'freeMolecularDrag' (Gallis et al. 2001 \
                             momentum and heat from the DSMC simulators); valid forces: {}",
                            FORCES.join(", ")
                        ),
                    ));
                }
                match e.key.as_str() {
                    "gravity" => {
                        let (g, exclude) = match &e.kind {
                            EntryKind::Value(v) if v.is_empty() => (read_g(constant)?, None),
                            EntryKind::Value(v) => {
                                return Err(FoamError::at_key(
                                    &v[0].loc,
                                    "gravity",
                                    "write 'gravity;' (value from constant/g) or 'gravity { \
                                     value (gx gy gz); excludeRegion { ... } }'",
                                ))
                            }
                            EntryKind::Dict(d) => {
                                let g = if d.contains("value") {
                                    vec3(d, "value")?
                                } else {
                                    read_g(constant)?
                                };
                                let ex = match d.opt_sub_dict("excludeRegion")? {
                                    Some(r) => Some(Region::from_dict(r, mesh)?),
                                    None => None,
                                };
                                (g, ex)
                            }
                        };
                        let d = match &e.kind {
                            EntryKind::Dict(d) => Some(d),
                            _ => None,
                        };
                        check_axial_gravity(mesh, &g, constant, d)?;
                        gravity = Some(Gravity { g, exclude });
                    }
                    "freeMolecularDrag" => {
                        let EntryKind::Dict(d) = &e.kind else {
                            return Err(FoamError::at_key(
                                &e.key_loc,
                                "freeMolecularDrag",
                                "expected a dictionary { specularFraction; thermalAccommodation; \
                                 coupling; }",
                            ));
                        };
                        let coupling = CouplingScheme::lookup(d, "coupling")?;
                        let transition = if d.contains("transitionCorrection") {
                            TransitionCorrection::lookup(d, "transitionCorrection")?
                        } else {
                            TransitionCorrection::None
                        };
                        if transition == TransitionCorrection::Loth
                            && coupling != CouplingScheme::OneWay
                        {
                            // twoWayDirect takes the force from the sampled deflections (Loth
                            // would be ignored) and twoWayIndirect deflects the gas with the
                            // free-molecular kernel (the exchange would not balance).
                            return Err(FoamError::at_key(
                                &d.value("transitionCorrection")?.loc,
                                "transitionCorrection",
                                format!(
                                    "transitionCorrection Loth is applied to the parcels only, so \
                                     it needs coupling oneWay; with coupling {coupling} the gas \
                                     side stays free-molecular and momentum would not balance. \
                                     Valid: transitionCorrection none with any coupling, or Loth \
                                     with oneWay"
                                ),
                            ));
                        }
                        drag = Some(FreeMolecularDrag {
                            specular_fraction: unit_interval(
                                d,
                                "specularFraction",
                                "the specular fraction",
                            )?,
                            accommodation: unit_interval(
                                d,
                                "thermalAccommodation",
                                "the thermal accommodation coefficient",
                            )?,
                            coupling,
                            transition,
                            key: e.key_loc.clone(),
                        });
                    }
                    other => {
                        return Err(FoamError::at_key(
                            &e.key_loc,
                            other,
                            format!(
                                "unknown particle force; valid forces: {}",
                                FORCES.join(", ")
                            ),
                        ))
                    }
                }
            }
        }

        for (key, why) in [
            (
                "dispersionModel",
                "turbulent dispersion needs a continuum turbulence model",
            ),
            (
                "surfaceFilmModel",
                "surface films need a continuum film model",
            ),
        ] {
            if sm.contains(key) {
                let v = sm.value(key)?;
                if v.as_text().ok() != Some("none") {
                    return Err(FoamError::at_key(
                        &v.loc,
                        key,
                        format!("{why}, and rarefoam's gas is DSMC; valid choices: none"),
                    ));
                }
            }
        }
        if sm.contains("radiation") {
            let on: bool = sm.lookup("radiation")?;
            if on {
                return Err(FoamError::at_key(
                    &sm.value("radiation")?.loc,
                    "radiation",
                    "parcel radiation is not modelled (the paper has none); valid: off",
                ));
            }
        }

        let heat_transfer = if sm.contains("heatTransferModel") {
            let v = sm.value("heatTransferModel")?;
            if v.as_text().ok() == Some("RanzMarshall") {
                return Err(FoamError::at_key(
                    &v.loc,
                    "heatTransferModel",
                    "RanzMarshall is a continuum Nusselt-number correlation, and rarefoam's gas \
                     is DSMC: use 'freeMolecular' (Gallis et al. 2001 heat from the simulators); \
                     valid choices: none, freeMolecular",
                ));
            }
            HeatTransfer::lookup(sm, "heatTransferModel")?
        } else {
            HeatTransfer::None
        };
        if heat_transfer == HeatTransfer::FreeMolecular && drag.is_none() {
            return Err(FoamError::at_key(
                &sm.value("heatTransferModel")?.loc,
                "heatTransferModel",
                "freeMolecular heat transfer comes with the gas coupling: add \
                 'freeMolecularDrag { ... }' to particleForces",
            ));
        }

        let collisions = if sm.contains("stochasticCollisionModel") {
            match sm.lookup_choice("stochasticCollisionModel", COLLISION_MODELS)? {
                "none" => None,
                _ => {
                    let c = sm.sub_dict("stochasticHardSphereCoeffs")?;
                    Some(StochasticCollisions {
                        e: unit_interval(c, "e", "the restitution coefficient")?,
                        initial_relative_speed: positive(
                            c,
                            "initialRelativeSpeed",
                            "the initial relative speed for (sigma c_r)max",
                        )?,
                    })
                }
            }
        } else {
            None
        };
        let need_thermal = heat_transfer != HeatTransfer::None || collisions.is_some();
        if need_thermal && (t0.is_none() || cp0.is_none()) {
            let missing = if t0.is_none() { "T0" } else { "Cp0" };
            return Err(FoamError::at_key(
                &cp.loc,
                missing,
                format!(
                    "required keyword '{missing}' is missing from constantProperties: the parcel \
                     temperature is evolved (heat transfer or stochastic collisions are on)"
                ),
            ));
        }

        // Injection.
        let mut injections = Vec::new();
        if let Some(im) = sm.opt_sub_dict("injectionModels")? {
            for e in &im.entries {
                let EntryKind::Dict(d) = &e.kind else {
                    return Err(FoamError::at_key(
                        &e.key_loc,
                        &e.key,
                        "expected an injector dictionary { type ...; }",
                    ));
                };
                injections.push(read_injection(&e.key, d, constant, mesh)?);
            }
        }
        if collisions.is_some() {
            if let Some(first) = injections.first() {
                if let Some(other) = injections.iter().find(|i| i.n_particle != first.n_particle) {
                    return Err(FoamError::at_key(
                        &sm.value("stochasticCollisionModel")?.loc,
                        "stochasticCollisionModel",
                        format!(
                            "stochastic collisions need one parcel weight: injector '{}' has \
                             nParticle {} and '{}' has {}",
                            first.name, first.n_particle, other.name, other.n_particle
                        ),
                    ));
                }
            }
        }

        let (patch_interaction, walls) = read_walls(sm, mesh)?;
        Ok(CloudConfig {
            name: name.to_string(),
            path: path.to_path_buf(),
            dict: dict.clone(),
            active,
            coupled,
            rho0,
            t0,
            cp0,
            gravity,
            drag,
            heat_transfer,
            injections,
            walls,
            patch_interaction,
            collisions,
            notes,
        })
    }
}

fn read_injection(name: &str, d: &Dict, constant: &Path, mesh: &TrackMesh) -> Result<Injection> {
    let kind = d.lookup_choice("type", INJECTION_MODELS)?;
    let basis = d.lookup_choice("parcelBasisType", &["fixed"])?;
    debug_assert_eq!(basis, "fixed");
    let n_particle = positive(d, "nParticle", "nParticle (grains per parcel)")?;
    let soi: f64 = d.lookup("SOI")?;
    if soi.is_nan() || soi < 0.0 {
        return Err(FoamError::at_key(
            &d.value("SOI")?.loc,
            "SOI",
            format!("the start of injection cannot be negative, found {soi}"),
        ));
    }
    let u0 = vec3(d, "U0")?;
    let size = SizeDistribution::from_dict(d.sub_dict("sizeDistribution")?)?;
    let kind = match kind {
        "manualInjection" => {
            let file: String = d.lookup("positionsFile")?;
            let path = constant.join(&file);
            let pd = read_list_file(&path)?;
            let vals: Vec<_> = pd
                .entries
                .iter()
                .filter(|e| e.key.is_empty())
                .filter_map(|e| match &e.kind {
                    EntryKind::Value(v) => Some(v),
                    _ => None,
                })
                .flatten()
                .collect();
            let list = match vals.as_slice() {
                [one] => *one,
                _ => {
                    return Err(FoamError::file(
                        &path,
                        "expected one list of points (x y z) after the FoamFile header",
                    ))
                }
            };
            let positions = match &list.kind {
                ValueKind::Scalars(s) if s.is_empty() => Vec::new(),
                _ => list
                    .as_vector_list()?
                    .into_iter()
                    .map(|p| Vec3::new(p[0], p[1], p[2]))
                    .collect(),
            };
            let ignore_out_of_bounds = d.lookup_opt::<bool>("ignoreOutOfBounds")?.unwrap_or(false);
            InjectionKind::Manual {
                file: path,
                positions,
                ignore_out_of_bounds,
                list_line: list.loc.line,
            }
        }
        _ => {
            let region = Region::from_dict(d.sub_dict("region")?, mesh)?;
            let amount = match (d.contains("numberDensity"), d.contains("volumeFraction")) {
                (true, false) => FillAmount::NumberDensity(positive(
                    d,
                    "numberDensity",
                    "the grain number density",
                )?),
                (false, true) => {
                    let a = positive(d, "volumeFraction", "the solid volume fraction")?;
                    if a >= 1.0 {
                        return Err(FoamError::at_key(
                            &d.value("volumeFraction")?.loc,
                            "volumeFraction",
                            format!("a volume fraction must be below 1, found {a}"),
                        ));
                    }
                    FillAmount::VolumeFraction(a)
                }
                _ => {
                    return Err(FoamError::at_key(
                        &d.loc,
                        "numberDensity",
                        "give exactly one of 'numberDensity' (grains per m3) and \
                         'volumeFraction'",
                    ))
                }
            };
            InjectionKind::Region { region, amount }
        }
    };
    Ok(Injection {
        name: name.to_string(),
        kind,
        soi,
        n_particle,
        u0,
        size,
    })
}

/// Read a file holding one list after its header. OpenFOAM's `IOField` stops reading at the end
/// of the list, so text after it is ignored (Debian's MPPICFoam `column` tutorial positions file
/// ends with a malformed comment, `/ ***...*** //`): when the whole file does not parse, it is
/// parsed again up to the last `)`.
fn read_list_file(path: &Path) -> Result<Dict> {
    match Dict::read(path) {
        Ok(d) => Ok(d),
        Err(first) => {
            let text = match std::fs::read(path) {
                Ok(b) => b,
                Err(_) => return Err(first),
            };
            let Ok(text) = String::from_utf8(text) else {
                return Err(first);
            };
            match text.rfind(')') {
                Some(end) => Dict::parse_str(&text[..=end], path).map_err(|_| first),
                None => Err(first),
            }
        }
    }
}

fn read_rebound(d: &Dict) -> Result<WallAction> {
    Ok(match d.lookup_choice("type", WALL_TYPES)? {
        "rebound" => WallAction::Rebound {
            e: unit_interval(d, "e", "the restitution coefficient")?,
            mu: unit_interval(d, "mu", "the tangential friction coefficient")?,
        },
        "stick" => WallAction::Stick,
        _ => WallAction::Escape,
    })
}

fn read_walls(sm: &Dict, mesh: &TrackMesh) -> Result<(PatchInteraction, Vec<Option<WallAction>>)> {
    let model = PatchInteraction::lookup(sm, "patchInteractionModel")?;
    let b = &mesh.boundary;
    let needs = |k: &PatchKind| matches!(k, PatchKind::Wall | PatchKind::Outflow);
    let mut walls: Vec<Option<WallAction>> = vec![None; b.kinds.len()];
    if model == PatchInteraction::StandardWallInteraction {
        let c = sm.sub_dict("standardWallInteractionCoeffs")?;
        let a = read_rebound(c)?;
        for (i, k) in b.kinds.iter().enumerate() {
            walls[i] = match k {
                PatchKind::Wall => Some(a),
                PatchKind::Outflow => Some(WallAction::Escape),
                _ => None,
            };
        }
        return Ok((model, walls));
    }
    let c = sm.sub_dict("localInteractionCoeffs")?;
    let list = c.value("patches")?;
    for (name, d) in list.as_named_dicts()? {
        let a = read_rebound(d)?;
        let mut hit = false;
        for (i, pn) in b.names.iter().enumerate() {
            if pn == name || (name.contains(['.', '*', '(', '|']) && regex_match(name, pn)) {
                walls[i] = Some(a);
                hit = true;
            }
        }
        if !hit {
            return Err(FoamError::at_key(
                &d.loc,
                "patches",
                format!(
                    "no mesh patch is named '{name}'; patches: {}",
                    b.names.join(", ")
                ),
            ));
        }
    }
    let missing: Vec<&str> = b
        .kinds
        .iter()
        .enumerate()
        .filter(|(i, k)| needs(k) && walls[*i].is_none())
        .map(|(i, _)| b.names[i].as_str())
        .collect();
    if !missing.is_empty() {
        return Err(FoamError::at_key(
            &list.loc,
            "patches",
            format!(
                "no interaction given for the wall/outflow patches {}: add an entry \
                 (type rebound, stick or escape) for each",
                missing.join(", ")
            ),
        ));
    }
    Ok((model, walls))
}
