//! The machine's memory, for the estimates every engine makes before and during a run (the gas
//! in `dsmc::check_memory` and `dsmc::particle_budget`, the cloud in `solid::estimate`).

/// The environment variable that caps the memory a run may plan for, in bytes (a share of a
/// node on a cluster, or a test): the smaller of it and the machine's available memory counts.
pub const LIMIT_VAR: &str = "RAREFOAM_MEMORY_LIMIT";

/// Bytes of memory available to the run: `MemAvailable` of /proc/meminfo, capped by
/// `RAREFOAM_MEMORY_LIMIT` when set; `None` when neither can be read.
pub fn mem_available() -> Option<u64> {
    let cap = std::env::var(LIMIT_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| *v > 0.0)
        .map(|v| v as u64);
    let machine = (|| {
        let s = std::fs::read_to_string("/proc/meminfo").ok()?;
        let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024)
    })();
    match (machine, cap) {
        (Some(m), Some(c)) => Some(m.min(c)),
        (m, c) => m.or(c),
    }
}
