//! FreeStream inflow against kinetic theory: a box open on all six sides (every face a `patch`
//! with FreeStream), no collisions, started with the free stream itself. The molecules of the
//! initial state leave within about two transit times (L / mean speed, about 150 steps here), so
//! after 400 steps the box holds only what the inflow put in, and it must still be the free
//! stream: number density n, drift U and temperature T. (Started empty, the box fills only
//! asymptotically: the slowest molecules of the distribution take arbitrarily long to cross it.) A wrong flux (Bird 1994 eq. 4.22) gives a
//! wrong density; a wrong velocity distribution of the entering molecules (Bird eq. 12.5, the
//! flux-weighted half-Maxwellian, not a Maxwellian) gives a wrong temperature and drift.
//!
//! Statistical error: the averages run over the last 200 of 400 steps after the box has filled.
//! A single snapshot of N particles has relative errors 1/sqrt(N) in density (Poisson),
//! sqrt(2/(3N)) in temperature and sqrt(kT/m)/sqrt(N) in each velocity component; averaging
//! over the window only reduces them, so 4 snapshot sigmas is a conservative tolerance.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;
use std::path::Path;

/// Cell values of an ascii field's internalField (scalars, or the x components of vectors).
fn internal_x(path: &Path) -> Vec<f64> {
    let t = fs::read_to_string(path).unwrap();
    let i = t.find("internalField").unwrap();
    let rest = &t[i..];
    let open = rest.find("\n(\n").expect("nonuniform field");
    let close = rest.find("\n)\n").unwrap();
    rest[open + 3..close]
        .lines()
        .map(|l| {
            let l = l.trim().trim_start_matches('(');
            l.split_whitespace().next().unwrap().parse().unwrap()
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn free_stream_keeps_an_open_box_at_the_free_stream() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    let (n, t, u): (f64, f64, f64) = (1e20, 300.0, 500.0);
    let dt = 2e-6;
    box_case(
        &c,
        &BoxCase {
            cells: [6, 6, 6],
            n_eq: 2.5e12,
            density: n,
            init_density: None,
            end_steps: 400,
            write_steps: 400,
            dt,
            all_patch: true,
            collision: "none".into(),
            velocity: [u, 0.0, 0.0],
            extra_control: format!(
                "functions {{ avg {{ type fieldAverage; restartTime {:e}; fields ( rhoN {{ mean on; }} ); }} }}",
                200.0 * dt
            ),
            ..Default::default()
        },
    );
    prepare(&c);
    let log = rarefoam(&c, &["run", "--threads", "2"]);
    if let Ok(k) = std::env::var("DSMC_TEST_KEEP") {
        copy_dir(&c, Path::new(&k));
    }
    let end = c.join("0.0008");
    assert!(end.is_dir(), "{log}");
    let rho = mean(&internal_x(&end.join("rhoNMean")));
    let temp = mean(&internal_x(&end.join("translationalT")));
    let ux = mean(&internal_x(&end.join("UMean")));
    let n_particles = n * 0.1f64.powi(3) / 2.5e12;
    let kb: f64 = 1.380649e-23;
    let m = 66.3e-27;
    let s_rho = 1.0 / n_particles.sqrt();
    let s_t = (2.0 / (3.0 * n_particles)).sqrt();
    let s_u = (kb * t / m).sqrt() / n_particles.sqrt();
    eprintln!("rhoN {rho:e} (n {n:e}, sigma {s_rho:.2e}), T {temp} (sigma {s_t:.2e}), Ux {ux} (sigma {s_u:.2})");
    assert!((rho / n - 1.0).abs() < 4.0 * s_rho, "rhoN {rho:e} vs {n:e}");
    assert!((temp / t - 1.0).abs() < 4.0 * s_t, "T {temp} vs {t}");
    assert!((ux - u).abs() < 4.0 * s_u, "Ux {ux} vs {u}");
}
