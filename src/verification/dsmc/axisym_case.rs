//! The axisymmetric argon case of the radial-weighting verification (`axisymCollisionRate`,
//! `axisymUniform`, tests/dsmc_axisym.rs): its case writer, the gas opened in memory and stepped
//! as `rarefoam run` steps it, and the measurements of a weighted gas.
//!
//! The domain is the meridional rectangle x in [0, L], r in [0, R], one cell thick in z with
//! empty front and back (the 2-D axisymmetric mode, `constant/axisymmetricProperties` with
//! `radialExtent R` and a `maxRadialWeightingFactor`), argon (VHS, d_ref 4.17e-10 m, omega 0.81,
//! T_ref 273 K) at 300 K and 1e20 m^-3. The ends and the outer cylinder are specular walls (or
//! FreeStream `patch`es), the axis a symmetryPlane (never reached: r >= 0).

use crate::dsmc::gas::Gas;
use crate::dsmc::particles::Particles;
use crate::foam::case::{Case, RunTime};
use crate::mesh::track::TrackMesh;
use crate::scene::{RunError, RunResult, StepContext};
use crate::verification::case_files::{header, write_files};
use std::path::Path;
use std::sync::Arc;

/// Boltzmann constant, J/K (CODATA 2018, exact).
const KB: f64 = 1.380649e-23;
/// Argon (Bird 1994, Table A1: VHS d_ref 4.17e-10 m at T_ref 273 K, omega 0.81, m 66.3e-27 kg).
pub const AR_MASS: f64 = 66.3e-27;
pub const AR_D: f64 = 4.17e-10;
pub const AR_OMEGA: f64 = 0.81;
pub const T_REF: f64 = 273.0;

/// An axisymmetric argon case (see the module documentation).
#[derive(Clone, Debug)]
pub struct AxiCase {
    /// Cells along x and r.
    pub cells: [usize; 2],
    pub length: f64,
    pub radius: f64,
    pub thickness: f64,
    pub n_eq: f64,
    /// Number density of dsmcInitialise (0: vacuum) and of the FreeStream, m^-3.
    pub density: f64,
    pub init_density: f64,
    pub temperature: f64,
    /// FreeStream drift and initial velocity (x axial, y radial, z azimuthal), m/s.
    pub velocity: [f64; 3],
    pub dt: f64,
    pub end_steps: usize,
    pub write_steps: usize,
    /// `maxRadialWeightingFactor` (radialExtent is `radius`); `None`: no axisymmetricProperties
    /// (a plain 3-D slab).
    pub max_factor: Option<f64>,
    /// `none` or `VariableHardSphere`.
    pub collision: String,
    pub wall_model: String,
    /// Patch types of the x = 0 end, the x = L end and the outer cylinder: `wall`, `patch` or
    /// `symmetryPlane`.
    pub xlo: String,
    pub xhi: String,
    pub outer: String,
    pub seed: u64,
}

impl Default for AxiCase {
    fn default() -> Self {
        AxiCase {
            cells: [10, 16],
            length: 0.1,
            radius: 0.1,
            thickness: 0.01,
            n_eq: 1e13,
            density: 1e20,
            init_density: 1e20,
            temperature: 300.0,
            velocity: [0.0; 3],
            dt: 5e-6,
            end_steps: 10,
            write_steps: 5,
            max_factor: Some(10.0),
            collision: "VariableHardSphere".into(),
            wall_model: "SpecularReflection".into(),
            xlo: "wall".into(),
            xhi: "wall".into(),
            outer: "wall".into(),
            seed: 1,
        }
    }
}

/// The mean of 1 / w over the cylinder for `w = 1 + f r / R` (continuous): the simulators per
/// unit of `n V / Fn`, `2 (1/f - ln(1 + f) / f^2)`.
pub fn mean_inverse_weight(f: f64) -> f64 {
    if f <= 0.0 {
        1.0
    } else {
        2.0 * (1.0 / f - (1.0 + f).ln() / (f * f))
    }
}

/// `nEquivalentParticles` giving about `n` simulators at the initial density.
pub fn n_eq_for(o: &AxiCase, n: f64) -> f64 {
    let v = std::f64::consts::PI * o.radius * o.radius * o.length;
    o.density * v * mean_inverse_weight(o.max_factor.unwrap_or(0.0)) / n
}

/// Write the case files (system/, constant/, 0/).
pub fn write_case(dir: &Path, o: &AxiCase) -> RunResult<()> {
    let [u, v, w] = o.velocity;
    let mut files = vec![
        ("system/blockMeshDict", block_mesh_dict(o)),
        ("system/controlDict", control_dict(o)),
        ("constant/dsmcProperties", dsmc_properties(o)),
        (
            "system/dsmcInitialiseDict",
            format!(
                "{}numberDensities {{ Ar {:e}; }}\ntemperature {};\nvelocity ({u} {v} {w});\n",
                header("dictionary", "system", "dsmcInitialiseDict"),
                o.init_density,
                o.temperature
            ),
        ),
        (
            "0/boundaryT",
            format!(
                "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\n{}",
                header("volScalarField", "0", "boundaryT"),
                boundary_field(o, true)
            ),
        ),
        (
            "0/boundaryU",
            format!(
                "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\n{}",
                header("volVectorField", "0", "boundaryU"),
                boundary_field(o, false)
            ),
        ),
    ];
    if let Some(f) = o.max_factor {
        files.push((
            "constant/axisymmetricProperties",
            format!(
                "{}radialExtent {:e};\nmaxRadialWeightingFactor {f};\n",
                header("dictionary", "constant", "axisymmetricProperties"),
                o.radius
            ),
        ));
    }
    write_files(dir, &files)
}

fn block_mesh_dict(o: &AxiCase) -> String {
    let (l, r, t) = (o.length, o.radius, o.thickness);
    let [nx, ny] = o.cells;
    format!(
        "{}scale 1;\nvertices ( (0 0 0) ({l} 0 0) ({l} {r} 0) (0 {r} 0) (0 0 {t}) ({l} 0 {t}) ({l} {r} {t}) (0 {r} {t}) );\n\
         blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} 1) simpleGrading (1 1 1) );\n\
         boundary (\n  xlo {{ type {}; faces ((0 4 7 3)); }}\n  xhi {{ type {}; faces ((1 2 6 5)); }}\n  \
         outer {{ type {}; faces ((3 7 6 2)); }}\n  axis {{ type symmetryPlane; faces ((0 1 5 4)); }}\n  \
         frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}\n);\n",
        header("dictionary", "system", "blockMeshDict"),
        o.xlo,
        o.xhi,
        o.outer
    )
}

fn control_dict(o: &AxiCase) -> String {
    format!(
        "{}application rarefoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
         deltaT {:e};\nwriteControl timeStep;\nwriteInterval {};\npurgeWrite 0;\nwriteFormat ascii;\n\
         writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 8;\n\
         runTimeModifiable false;\nseed {};\n",
        header("dictionary", "system", "controlDict"),
        o.end_steps as f64 * o.dt,
        o.dt,
        o.write_steps,
        o.seed
    )
}

/// `constant/dsmcProperties`: FreeStream inflow when a boundary is a `patch`.
fn dsmc_properties(o: &AxiCase) -> String {
    let any_patch = [&o.xlo, &o.xhi, &o.outer].iter().any(|s| *s == "patch");
    let inflow = if any_patch {
        format!(
            "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs {{ numberDensities {{ Ar {:e}; }} }}\n",
            o.density
        )
    } else {
        "InflowBoundaryModel none;\n".into()
    };
    format!(
        "{}nEquivalentParticles {:e};\nWallInteractionModel {};\nMixedDiffuseSpecularCoeffs {{ diffuseFraction 0.5; }}\n\
         BinaryCollisionModel {};\nVariableHardSphereCoeffs {{ Tref {T_REF}; }}\n{inflow}\
         typeIdList (Ar);\nmoleculeProperties {{ Ar {{ mass {AR_MASS:e}; diameter {AR_D:e}; internalDegreesOfFreedom 0; omega {AR_OMEGA}; }} }}\n",
        header("dictionary", "constant", "dsmcProperties"),
        o.n_eq,
        o.wall_model,
        o.collision
    )
}

/// The `boundaryField` of `boundaryT` (`temperature`) or `boundaryU`.
fn boundary_field(o: &AxiCase, temperature: bool) -> String {
    let [u, v, w] = o.velocity;
    let bc = |kind: &str| -> String {
        match kind {
            "symmetryPlane" => "type symmetryPlane;".into(),
            "wall" if !temperature => "type noSlip;".into(),
            "patch" if !temperature => format!("type fixedValue; value uniform ({u} {v} {w});"),
            _ => format!("type fixedValue; value uniform {};", o.temperature),
        }
    };
    format!(
        "boundaryField {{\n  xlo {{ {} }}\n  xhi {{ {} }}\n  outer {{ {} }}\n  axis {{ type symmetryPlane; }}\n  frontAndBack {{ type empty; }}\n}}\n",
        bc(&o.xlo),
        bc(&o.xhi),
        bc(&o.outer)
    )
}

/// Mesh (built-in blockMesh) and initialise (dsmcInitialise) a written case.
pub fn prepare(dir: &Path) -> RunResult<()> {
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    Ok(())
}

/// A case opened in memory: the gas of its start time, stepped by [`Opened::step`].
pub struct Opened {
    pub gas: Gas,
    pub seed: u64,
    pub time: f64,
    pub step: u64,
    pub dt: f64,
}

impl Opened {
    pub fn open(dir: &Path) -> RunResult<Opened> {
        let case = Case::open(dir)?;
        let rt = RunTime::start(&case)?;
        let mesh: Arc<TrackMesh> = Arc::new(crate::scene::read_mesh(&case)?);
        let seed = case.control.seed;
        let gas = crate::dsmc::build_gas(&case, &mesh, &rt)?
            .ok_or_else(|| RunError::Other("the case has no gas".into()))?;
        Ok(Opened {
            gas,
            seed,
            time: rt.value(),
            step: rt.index().max(0) as u64,
            dt: rt.delta_t(),
        })
    }

    /// One step of the gas, as `rarefoam run` takes it.
    pub fn step(&mut self) -> RunResult<()> {
        let ctx = StepContext {
            seed: self.seed,
            step: self.step + 1,
            time: self.time,
            dt: self.dt,
        };
        self.gas.evolve(&ctx)?;
        self.step += 1;
        self.time += self.dt;
        Ok(())
    }
}

/// Real molecules per radial bin (`bins` equal bins of r over [0, radius], cells by their centroid
/// radius) and the bins' volumes of revolution.
pub fn radial_bins(g: &Gas, bins: usize, radius: f64) -> (Vec<f64>, Vec<f64>) {
    let vols = g.mesh.density_volumes();
    let r = g
        .mesh
        .cell_radii()
        .unwrap_or_else(|| g.mesh.geom.cell_centres.iter().map(|c| c.y).collect());
    let mut real = vec![0.0; bins];
    let mut vol = vec![0.0; bins];
    for c in 0..g.mesh.n_cells() {
        let b = ((r[c] / radius * bins as f64) as usize).min(bins - 1);
        let n = (g.cell_start[c + 1] - g.cell_start[c]) as f64;
        real[b] += n * g.axi.real_per_volume[c] * vols[c];
        vol[b] += vols[c];
    }
    (real, vol)
}

/// The translational temperature of the whole gas, each simulator counted with its cell's
/// weight (single species of mass `m`).
pub fn temperature(g: &Gas, m: f64) -> f64 {
    let (mut sw, mut su, mut se) = (0.0, crate::foam::mesh_io::Vec3::zeros(), 0.0);
    for c in 0..g.mesh.n_cells() {
        let w = g.axi.w(c);
        for i in g.cell_start[c] as usize..g.cell_start[c + 1] as usize {
            let u = g.p.velocity[i];
            sw += w;
            su += u * w;
            se += w * u.norm_squared();
        }
    }
    if sw == 0.0 {
        return 0.0;
    }
    let um = su / sw;
    m * (se / sw - um.norm_squared()) / (3.0 * KB)
}

/// `<sigma_T c_r>` of a VHS argon gas in equilibrium at `t` (physics.md 6.1, nu / n).
pub fn sigma_cr_mean(t: f64) -> f64 {
    4.0 * AR_D
        * AR_D
        * (std::f64::consts::PI * KB * T_REF / AR_MASS).sqrt()
        * (t / T_REF).powf(1.0 - AR_OMEGA)
}

/// An empty particle set of the gas's layout (for tests that clear the domain every step).
pub fn empty_like(g: &Gas) -> Particles {
    Particles::new(g.p.vib_stride)
}
