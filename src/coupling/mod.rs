//! The exchange of momentum and energy between the DSMC gas and the solid parcels: one file per
//! scheme, named by its `freeMolecularDrag { coupling ...; }` keyword (physics.md 2):
//!
//! * [`one_way`]: the Gallis et al. (2001) cell sum acts on the parcels; the gas does not feel
//!   them;
//! * [`two_way_indirect`]: the cell sum acts on the parcels, and sampled deflections of the gas
//!   molecules give the gas the opposite change on average;
//! * [`two_way_direct`]: Burt & Boyd (2004): the sampled deflections act on both, exactly.
//!
//! The scene calls [`Coupling::exchange`] once per step, after the gas has moved, collided and
//! been sorted by cell, and before the parcels move: the parcels feel the gas of this step and
//! the gas carries the deflections into the next one. Neither engine knows the other: the
//! coupling reads the gas's per-cell slices and the parcels' columns.

pub mod one_way;
pub mod two_way_direct;
pub mod two_way_indirect;

use crate::config::cloud::CloudConfig;
use crate::config::cloud::{CouplingScheme, HeatTransfer, TransitionCorrection};
use crate::context::{RunError, RunResult, StepContext};
use crate::dsmc::gas::Gas;
use crate::dsmc::models::KB;
use crate::dsmc::species::{vhs_mean_free_path, Species};
use crate::foam::mesh_io::Vec3;
use crate::solid::gallis::{GasCell, Surface};
use crate::solid::SolidCloud;

/// Totals since the start of the run (not part of the restart state).
#[derive(Clone, Copy, Debug, Default)]
pub struct CouplingStats {
    /// Parcel-steps spent at Kn_p < 10, where the free-molecular model breaks down (the paper's
    /// section 5.2).
    pub low_knudsen: u64,
    /// Momentum and energy given by the gas to the parcels (all grains), N s and J.
    pub gas_impulse: Vec3,
    pub gas_energy: f64,
    /// Gas simulators deflected by the parcels (two-way schemes).
    pub deflections: u64,
}

/// The gas-parcel coupling of a scene with both phases and `freeMolecularDrag`.
pub struct Coupling {
    pub scheme: CouplingScheme,
    /// The grains' gas-surface interaction (specular fraction, thermal accommodation).
    pub surface: Surface,
    pub transition: TransitionCorrection,
    /// `heatTransferModel freeMolecular`: the exchange changes the parcel temperature.
    pub heat: bool,
    /// Per-cell (sigma c_r)max of the gas deflections (two-way schemes), m3/s; empty until the
    /// first deflection, restarted from the solid's state file.
    pub gas_sigma_cr_max: Vec<f64>,
    /// Particle Knudsen number per cell (mean free path over the cell's mean parcel diameter)
    /// of the last exchange; empty before the first, 0 in cells without parcels or gas.
    pub kn_cell: Vec<f64>,
    pub stats: CouplingStats,
}

impl Coupling {
    /// The coupling a cloud asks for (`None` without `freeMolecularDrag`).
    pub fn new(config: &CloudConfig) -> Option<Coupling> {
        let drag = config.drag.as_ref()?;
        Some(Coupling {
            scheme: drag.coupling,
            surface: Surface {
                specular: drag.specular_fraction,
                accommodation: drag.accommodation,
            },
            transition: drag.transition,
            heat: config.heat_transfer == HeatTransfer::FreeMolecular,
            gas_sigma_cr_max: Vec::new(),
            kn_cell: Vec::new(),
            stats: CouplingStats::default(),
        })
    }

    /// One exchange over the step `ctx` (see the module documentation for its place in the
    /// step). The gas must be sorted by cell.
    pub fn exchange(
        &mut self,
        gas: &mut Gas,
        cloud: &mut SolidCloud,
        ctx: &StepContext,
    ) -> RunResult<()> {
        gas_sorted(gas, cloud.mesh.n_cells())?;
        match self.scheme {
            CouplingScheme::OneWay => one_way::exchange(self, gas, cloud, ctx.dt),
            CouplingScheme::TwoWayIndirect => two_way_indirect::exchange(self, gas, cloud, ctx),
            CouplingScheme::TwoWayDirect => two_way_direct::exchange(self, gas, cloud, ctx),
        }
    }

    /// The per-cell (sigma c_r)max of the deflections, sized for `n_cells` on first use.
    fn deflection_majorants(&mut self, n_cells: usize) -> &mut [f64] {
        if self.gas_sigma_cr_max.len() != n_cells {
            self.gas_sigma_cr_max = vec![0.0; n_cells];
        }
        &mut self.gas_sigma_cr_max
    }

    /// Lines for the log: what the exchange did so far, and a warning when parcels sat where
    /// the free-molecular model breaks down. `cloud` names the cloud's `Knp.<cloud>` field.
    pub fn report(&self, cloud: &str) -> Vec<String> {
        let s = &self.stats;
        let mut out = vec![format!(
            "coupling {}: gas to parcels {:.4e} N s, {:.4e} J; {} gas simulators deflected",
            self.scheme,
            s.gas_impulse.norm(),
            s.gas_energy,
            s.deflections
        )];
        if s.low_knudsen > 0 {
            out.push(format!(
                "warning: {} parcel-steps at Kn_p < 10, where the free-molecular model breaks \
                 down (paper section 5.2): see the Knp.{cloud} field",
                s.low_knudsen
            ));
        }
        out
    }
}

/// The DSMC simulators of one cell as a deflection changes them (the gas engine's columns).
pub struct CellGasMut<'a> {
    pub velocity: &'a mut [Vec3],
    /// Rotational energy of each simulator, J.
    pub e_rot: &'a mut [f64],
    /// Species index of each simulator.
    pub species: &'a [u16],
    /// Molecular mass per species, kg.
    pub species_mass: &'a [f64],
    /// Rotational degrees of freedom per species.
    pub species_zeta: &'a [f64],
    /// The cell's volume (of revolution in the axisymmetric mode), m3.
    pub volume: f64,
}

impl<'a> CellGasMut<'a> {
    /// The simulators `r` of the gas's columns (one cell's, sorted) with the species tables and
    /// the cell's volume.
    pub fn of(
        gas: &'a mut crate::dsmc::particles::Particles,
        r: std::ops::Range<usize>,
        species: (&'a [f64], &'a [f64]),
        volume: f64,
    ) -> CellGasMut<'a> {
        CellGasMut {
            velocity: &mut gas.velocity[r.clone()],
            e_rot: &mut gas.erot[r.clone()],
            species: &gas.species[r],
            species_mass: species.0,
            species_zeta: species.1,
            volume,
        }
    }
}

/// The sampling of deflections in one cell: the step, the cell's majorant (raised when a pair
/// exceeds it), the grains' surface and the parcel's random stream.
pub struct Sampling<'a> {
    pub dt: f64,
    pub sigma_cr_max: &'a mut f64,
    pub surface: Surface,
    pub rng: &'a mut crate::rng::Rng,
}

/// The gas must have been sorted by cell (its collision phase) before the exchange.
fn gas_sorted(gas: &Gas, n_cells: usize) -> RunResult<()> {
    if gas.cell_start.len() != n_cells + 1 || gas.cell_start[n_cells] as usize != gas.p.len() {
        return Err(RunError::Other(
            "the gas simulators are not sorted by cell at the gas-parcel coupling (the gas \
             phases must come first)"
                .into(),
        ));
    }
    Ok(())
}

/// Per-species molecular mass and rotational degrees of freedom for the coupling kernels.
fn species_mass_zeta(sp: &[Species]) -> (Vec<f64>, Vec<f64>) {
    (
        sp.iter().map(|s| s.mass).collect(),
        sp.iter().map(|s| s.rot_dof).collect(),
    )
}

/// A cell's parcel-gas (sigma c_r)max starts, on first use, at the largest sigma c_r over the
/// cell's simulators against the parcel velocity `vp`.
fn start_sigma_cr_max(smax: &mut f64, gas_velocity: &[Vec3], vp: &Vec3, sigma: f64) {
    if *smax == 0.0 {
        *smax = gas_velocity
            .iter()
            .map(|v| sigma * (v - vp).norm())
            .fold(f64::MIN_POSITIVE, f64::max);
    }
}

/// The equilibrium VHS mean free path of a cell's gas (Bird 1994 eq. 4.65, physics.md 1.4):
/// `lambda = (T/T_ref)^(omega - 1/2) / (sqrt 2 pi d_ref^2 n)`, with the number-weighted mean
/// d_ref and omega of the cell's simulators (each `weight` real molecules in `volume`) and T
/// their translational temperature, as the written `meanFreePath` has it. `t_ref` is the
/// collision model's `Tref`; without one, or where the cell has no temperature (one simulator,
/// or all at one velocity), the ratio is 1: the hard-sphere path of the reference diameter.
fn mean_free_path(gas: &GasCell, sp: &[Species], t_ref: Option<f64>) -> f64 {
    let n = gas.species.len() as f64;
    let n_real = n * gas.weight / gas.volume;
    let (mut dbar, mut wbar, mut mass, mut mom, mut mc2) = (0.0, 0.0, 0.0, Vec3::zeros(), 0.0);
    for (&s, c) in gas.species.iter().zip(gas.velocity) {
        let sp = &sp[s as usize];
        dbar += sp.d_ref;
        wbar += sp.omega;
        mass += sp.mass;
        mom += c * sp.mass;
        mc2 += sp.mass * c.norm_squared();
    }
    let (dbar, wbar) = (dbar / n, wbar / n);
    // 3 k T N = sum m c^2 - |sum m c|^2 / sum m
    let t = (mc2 - mom.norm_squared() / mass) / (3.0 * KB * n);
    let ratio = match t_ref {
        Some(tr) if t > 0.0 => t / tr,
        _ => 1.0,
    };
    vhs_mean_free_path(ratio, wbar, dbar, n_real)
}

/// The particle Knudsen number per cell for the output (`kn_cell`: the cell's VHS mean
/// free path over its parcels' mean diameter); returns the parcels at Kn_p < 10.
fn knudsen_field(c: &mut Coupling, gas: &Gas, cloud: &SolidCloud) -> u64 {
    let mesh = &*cloud.mesh;
    let n_cells = mesh.n_cells();
    let sp = &gas.species().species;
    let weight = gas.props.n_equivalent;
    let vols = mesh.density_volumes();
    let cs = &gas.cell_start;
    c.kn_cell.clear();
    c.kn_cell.resize(n_cells, 0.0);
    let mut dsum = vec![0.0; n_cells];
    let mut cnt = vec![0.0; n_cells];
    for (t, d) in cloud.parcels.tet.iter().zip(&cloud.parcels.d) {
        dsum[t.cell as usize] += d;
        cnt[t.cell as usize] += 1.0;
    }
    let mut lambda = vec![f64::INFINITY; n_cells];
    for cell in 0..n_cells {
        let r = cs[cell] as usize..cs[cell + 1] as usize;
        if cnt[cell] == 0.0 || r.is_empty() {
            continue;
        }
        // Fn w_c / V_c (the gas's `real_per_volume`), in the 3-D order of operations.
        let cell_gas = GasCell {
            velocity: &gas.p.velocity[r.clone()],
            species: &gas.p.species[r.clone()],
            e_rot: &gas.p.erot[r],
            species_mass: &[],
            species_zeta: &[],
            weight: weight * gas.axi.weight[cell],
            volume: vols[cell],
        };
        lambda[cell] = mean_free_path(&cell_gas, sp, gas.props.collision.t_ref);
        c.kn_cell[cell] = lambda[cell] / (dsum[cell] / cnt[cell]);
    }
    cloud
        .parcels
        .tet
        .iter()
        .zip(&cloud.parcels.d)
        .filter(|(t, &d)| lambda[t.cell as usize] / d < 10.0)
        .count() as u64
}
