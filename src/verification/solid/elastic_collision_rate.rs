//! `rarefoam verify elastic-collision-rate`: the e = 1 equilibrium collision rate of the
//! stochastic solid collisions in one cell of Maxwellian parcels against kinetic theory; and the
//! collision loop of such a cell that tests/solid_collide.rs shares.

use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose};
use crate::scene::RunResult;
use crate::solid::collide::{collide_cell, granular_temperature, CellParcels, Collision};
use crate::verification::report::{all_within, CaseReport, Rung};
use rand_distr::{Distribution, StandardNormal};
use std::time::Instant;

/// One cell of elastic parcels and its time step.
#[derive(Clone, Copy, Debug)]
pub struct ElasticCell {
    /// Parcel diameter, m.
    pub d: f64,
    /// Grains per parcel.
    pub w: f64,
    /// Cell volume, m^3.
    pub vol: f64,
    /// Time step, s.
    pub dt: f64,
    /// `(sigma c_r)max` at the start.
    pub smax: f64,
}

/// The NTC collisions of the `u.len()` parcels of `cell`, elastic (e = 1), over the steps `steps`
/// (the stream of step s is `stream(seed, s, SolidCollide, 0)`). Returns the number of
/// collisions. Shared by `elastic-collision-rate` and tests/solid_collide.rs.
pub fn elastic_collisions(
    u: &mut [Vec3],
    cell: &ElasticCell,
    seed: u64,
    steps: std::ops::Range<u64>,
) -> u64 {
    let ElasticCell {
        d,
        w,
        vol,
        dt,
        smax,
    } = *cell;
    let n = u.len();
    let mut t = vec![0.0; n];
    let (dd, rho, cp) = (vec![d; n], vec![1000.0; n], vec![1.0; n]);
    let mut smax = smax;
    let mut coll = 0u64;
    for s in steps {
        let mut r = stream(seed, s, Purpose::SolidCollide, 0);
        coll += collide_cell(
            CellParcels {
                u,
                temperature: &mut t,
                d: &dd,
                rho: &rho,
                cp: &cp,
            },
            &Collision {
                weight: w,
                dt,
                e: 1.0,
            },
            vol,
            &mut smax,
            &mut r,
        )
        .collisions;
    }
    coll
}

/// `elastic-collision-rate`: e = 1, Maxwellian parcels (theta = 1) in one cell; accepted
/// collisions per step against kinetic theory N (N-1)/2 W pi d^2 <c_r> dt / V with
/// <c_r> = 4 sqrt(theta/pi), theta set exactly (and kept by the elastic collisions).
/// Tolerance: 4 Poisson sigma of the count.
pub fn elastic_collision_rate(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[(usize, u64)] = if quick {
        &[(1000, 2000), (3000, 2000)]
    } else {
        &[(1000, 2000), (3000, 4000), (10000, 8000), (30000, 16000)]
    };
    let mut rungs = Vec::new();
    for (k, &(n, steps)) in ladder.iter().enumerate() {
        let clock = Instant::now();
        let (d, w, vol, theta) = (1e-3, 2.0, 1.0, 1.0);
        // dt so that about 1 % of the parcels collide per step.
        let pi = std::f64::consts::PI;
        let cr = 4.0 * (theta / pi).sqrt();
        let nu = (n as f64 - 1.0) * w * pi * d * d * cr / vol;
        let dt = 0.01 / nu;
        let mut rng = stream(77 + k as u64, 0, Purpose::Initialise, 0);
        let mut u: Vec<Vec3> = (0..n)
            .map(|_| {
                Vec3::new(
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                )
            })
            .collect();
        // Zero mean and exactly theta: elastic collisions keep it, so <c_r> = 4 sqrt(theta/pi)
        // once the collisions have made the distribution Maxwellian (it starts Maxwellian).
        let mean = u.iter().fold(Vec3::zeros(), |a, b| a + b) / n as f64;
        u.iter_mut().for_each(|v| *v -= mean);
        let sc = (theta / granular_temperature(&u)).sqrt();
        u.iter_mut().for_each(|v| *v *= sc);
        let cell = ElasticCell {
            d,
            w,
            vol,
            dt,
            smax: pi * d * d * 3.0 * cr,
        };
        let coll = elastic_collisions(&mut u, &cell, 77 + k as u64, 1..steps + 1);
        let nf = n as f64;
        let expected = steps as f64 * 0.5 * nf * (nf - 1.0) * w * pi * d * d * cr * dt / vol;
        let value = coll as f64 / expected;
        rungs.push(Rung {
            label: format!("parcels={n} steps={steps}"),
            work: nf * steps as f64,
            run_time_s: clock.elapsed().as_secs_f64(),
            value,
            error: (value - 1.0).abs(),
            tolerance: 4.0 / expected.sqrt(),
        });
    }
    let pass = all_within(&rungs);
    Ok(vec![CaseReport {
        case: "elastic-collision-rate".into(),
        quantity: "accepted collisions / kinetic theory N(N-1)/2 W pi d^2 <c_r> dt/V, e = 1".into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![
            "0-D cell of Maxwellian parcels (theta = 1 m2/s2 exactly), <c_r> = 4 \
             sqrt(theta/pi); tolerance 4/sqrt(count) (Poisson)"
                .into(),
        ],
    }])
}
