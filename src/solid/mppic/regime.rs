//! Per-cell regime switch between stochastic collisions and MPPIC (issue 6; no peer code has it).
//!
//! ```text
//! subModels
//! {
//!     stochasticCollisionModel stochasticHardSphere;   // the dilute model (required)
//!     packingModel explicit; ...                        // the dense model (MPPIC, required)
//!     regimeSwitch
//!     {
//!         alphaMppic       0.3;    // a stochastic cell becomes MPPIC when alpha > alphaMppic
//!         alphaStochastic  0.2;    // an MPPIC cell becomes stochastic when alpha < alphaStochastic
//!     }
//! }
//! ```
//!
//! alpha is the cell volume fraction `sum(N w_r V_p) / V_cell` of the parcels in the cell after the
//! step's normal move (`w_r` the radial weight and `V_cell` the volume of revolution in the
//! axisymmetric mode). The two thresholds make a hysteresis loop: a cell whose fraction fluctuates
//! about one threshold (the counting noise of a few tens of parcels) does not flicker between the
//! models. Every cell starts stochastic. The state (each cell's regime and its number of switches)
//! is kept across steps and written to `<time>/uniform/mppicState`, so a restart is bit-exact.
//!
//! Which cells MPPIC treats: the dense cells (the hysteresis state) and every cell sharing a mesh
//! point with a dense cell. The averages of a dense cell live on its points (dual averaging), so its
//! packing stress gradient reaches into those neighbours; treating only the dense cells themselves
//! lets grains fall unchecked into the top cell of a bed and over-pack it (alpha 0.8 in the settling
//! column, against 0.6 with the one-cell halo).
//!
//! What each model means for a parcel in a cell of the other regime:
//! - the MPPIC averages are deposited by every parcel (the grid fields are the physical volume
//!   fraction and mean velocity, and the packing stress gradient at the edge of a dense region needs
//!   the dilute neighbours), but the packing, damping and isotropy corrections are applied only to
//!   parcels whose cell is MPPIC-treated: a parcel of a stochastic cell keeps its velocity;
//! - stochastic collisions (NTC, `solid::collide::collide_cell`, the solid engine's model) run only
//!   in the cells MPPIC does not treat, among the parcels there; an MPPIC cell has no collisions (its granular
//!   pressure is the packing stress). A parcel moved by an MPPIC correction into a stochastic cell
//!   in the same step takes part in that cell's collisions (a correction moves a parcel by
//!   `|u_c| dt`, a fraction of a cell, so only the interface layer is concerned).
//!
//! Cost: while no cell is dense the MPPIC models do nothing at all: no average is deposited and
//! none of the per-parcel or per-slot MPPIC arrays is allocated; the switch costs one pass over the
//! parcels per step (the cell volume fractions).

use crate::config::cloud::mppic::RegimeSwitchCoeffs;
use crate::mesh::track::TrackMesh;
use crate::solid::collide::{collide_all, CollideCounts, Collision, SortedCells};
use crate::solid::mppic::{parcel_volume, ParcelsView};

#[derive(Clone, Debug)]
pub struct RegimeSwitch {
    /// alpha above which a stochastic cell switches to MPPIC.
    pub alpha_mppic: f64,
    /// alpha below which an MPPIC cell switches back to stochastic collisions.
    pub alpha_stochastic: f64,
    /// Per cell: dense by the hysteresis rule (the state carried from step to step).
    pub dense: Vec<bool>,
    /// Per cell: treated by MPPIC this step: a dense cell or a cell sharing a mesh point with one
    /// (the reach of the averages: a dense cell's packing stress lives on its points).
    pub mppic: Vec<bool>,
    /// Cells sharing a point with cell c: `near[near_start[c]..near_start[c + 1]]`.
    near_start: Vec<u32>,
    near: Vec<u32>,
    /// Per cell: switches (either way) since the start of the run.
    pub switches: Vec<u32>,
    /// Cells in the MPPIC regime after the last decision.
    pub n_dense: usize,
    /// Cell volume fractions of the last decision.
    pub alpha: Vec<f64>,
    /// 1 / cell volume (of revolution in the axisymmetric mode).
    inv_volume: Vec<f64>,
}

impl RegimeSwitch {
    /// The switch of the parsed `regimeSwitch` on the mesh, every cell stochastic.
    pub fn from_config(c: &RegimeSwitchCoeffs, mesh: &TrackMesh) -> RegimeSwitch {
        RegimeSwitch::new(c.alpha_mppic, c.alpha_stochastic, mesh)
    }

    pub fn new(alpha_mppic: f64, alpha_stochastic: f64, mesh: &TrackMesh) -> RegimeSwitch {
        let n = mesh.n_cells();
        let vols = mesh
            .axi
            .as_ref()
            .map_or(&mesh.geom.cell_volumes, |a| &a.cell_volumes);
        // Point -> cells, then cell -> cells sharing a point.
        let n_points = mesh.mesh.points.len();
        let mut point_cells: Vec<Vec<u32>> = vec![Vec::new(); n_points];
        for c in 0..n {
            for &f in mesh.cells.get(c) {
                for &p in mesh.mesh.faces.get(f as usize) {
                    let pc = &mut point_cells[p as usize];
                    if pc.last() != Some(&(c as u32)) && !pc.contains(&(c as u32)) {
                        pc.push(c as u32);
                    }
                }
            }
        }
        let mut near_start = vec![0u32];
        let mut near = Vec::new();
        let mut buf: Vec<u32> = Vec::new();
        for c in 0..n {
            buf.clear();
            for &f in mesh.cells.get(c) {
                for &p in mesh.mesh.faces.get(f as usize) {
                    buf.extend_from_slice(&point_cells[p as usize]);
                }
            }
            buf.sort_unstable();
            buf.dedup();
            near.extend_from_slice(&buf);
            near_start.push(near.len() as u32);
        }
        RegimeSwitch {
            alpha_mppic,
            alpha_stochastic,
            dense: vec![false; n],
            mppic: vec![false; n],
            near_start,
            near,
            switches: vec![0; n],
            n_dense: 0,
            alpha: vec![0.0; n],
            inv_volume: vols.iter().map(|v| 1.0 / v).collect(),
        }
    }

    /// Each cell's volume fraction from the parcels and the hysteresis update of its regime;
    /// returns the number of cells in the MPPIC regime.
    pub fn decide(&mut self, mesh: &TrackMesh, p: &ParcelsView) -> usize {
        self.alpha.iter_mut().for_each(|a| *a = 0.0);
        for i in 0..p.len() {
            let c = p.tet[i].cell as usize;
            self.alpha[c] += p.n_particle[i] * mesh.radial_weight(c) * parcel_volume(p.d[i]);
        }
        let mut n = 0;
        for c in 0..self.alpha.len() {
            let a = self.alpha[c] * self.inv_volume[c];
            self.alpha[c] = a;
            let was = self.dense[c];
            let now = if was {
                a >= self.alpha_stochastic
            } else {
                a > self.alpha_mppic
            };
            if now != was {
                self.dense[c] = now;
                self.switches[c] += 1;
            }
            n += now as usize;
        }
        self.n_dense = n;
        self.spread();
        n
    }

    /// The MPPIC cells of this step from the dense ones.
    fn spread(&mut self) {
        self.mppic.iter_mut().for_each(|m| *m = false);
        for c in 0..self.dense.len() {
            if self.dense[c] {
                let r = self.near_start[c] as usize..self.near_start[c + 1] as usize;
                for &k in &self.near[r] {
                    self.mppic[k as usize] = true;
                }
            }
        }
    }

    /// Whether the parcels of `cell` take the MPPIC corrections this step.
    #[inline]
    pub fn is_mppic(&self, cell: u32) -> bool {
        self.mppic[cell as usize]
    }

    /// The state for `uniform/mppicState` (one line per list).
    pub fn state_text(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!("regime {}\n(\n", self.dense.len()));
        for d in &self.dense {
            s.push_str(if *d { "1\n" } else { "0\n" });
        }
        s.push_str(");\n");
        s.push_str(&format!("regimeSwitches {}\n(\n", self.switches.len()));
        for n in &self.switches {
            s.push_str(&format!("{n}\n"));
        }
        s.push_str(");\n");
        s
    }

    /// Restore the state written by [`RegimeSwitch::state_text`]: per cell its regime (0
    /// stochastic, else dense) and its number of switches (one value per cell: the restart
    /// reader, `solid/io.rs`, checks the lengths).
    pub fn restore(&mut self, regime: &[i64], switches: &[i64]) {
        self.dense = regime.iter().map(|x| *x != 0).collect();
        self.switches = switches.iter().map(|x| *x as u32).collect();
        self.n_dense = self.dense.iter().filter(|d| **d).count();
        self.spread();
    }
}

/// Stochastic collisions of the solid engine restricted to the cells not treated by MPPIC
/// (`mppic[c]` false); `mppic` None: every cell (exactly `collide_all`). Each cell draws from the
/// same stream as in `collide_all` (seed, step, SolidCollide, cell), so the result does not
/// depend on the thread count and a cell that is stochastic collides exactly as it would without
/// the switch.
pub fn collide_cells(
    mppic: Option<&[bool]>,
    cells: SortedCells,
    c: &Collision,
    seed: u64,
    step: u64,
) -> CollideCounts {
    match mppic {
        Some(mppic) => cells.collide(|k| !mppic[k], c, seed, step),
        None => collide_all(cells, c, seed, step),
    }
}
