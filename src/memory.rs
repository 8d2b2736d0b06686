//! The machine's memory, for the estimates every engine makes before a run starts (the gas in
//! `dsmc::check_memory`, the cloud in `solid::estimate`).

/// Bytes of memory available (`MemAvailable` of /proc/meminfo), if it can be read.
pub fn mem_available() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
