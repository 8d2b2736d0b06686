//! Test helpers for the blockMesh comparison with Debian's OpenFOAM v1912: prepare a case from a
//! tutorial, run Debian's blockMesh, read its ascii polyMesh, compare with ours.
#![allow(dead_code)]

use rarefoam::foam::mesh_io::PolyMesh;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const EXAMPLES: &str = "/usr/share/doc/openfoam-examples/examples";

/// Is Debian's blockMesh installed? In CI (`CI` set) its absence is a failure.
pub fn debian_available() -> bool {
    let ok = Path::new("/usr/bin/blockMesh").exists() && Path::new(EXAMPLES).exists();
    if !ok && std::env::var_os("CI").is_some() {
        panic!(
            "CI is set but Debian's OpenFOAM (/usr/bin/blockMesh, openfoam-examples) is missing"
        );
    }
    if !ok {
        eprintln!("skipping: Debian's blockMesh or openfoam-examples not installed");
    }
    ok
}

pub const CONTROL_DICT: &str =
    "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
application blockMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1;
writeControl timeStep; writeInterval 1; writeFormat ascii; writePrecision 17; writeCompression off;
timeFormat general; timePrecision 6;
";

fn copy_tree(src: &Path, dst: &Path) -> std::io::Result<()> {
    fs::create_dir_all(dst)?;
    for e in fs::read_dir(src)? {
        let e = e?;
        let name = e.file_name();
        let s = e.path();
        // follow symbolic links (some tutorials link a shared blockMeshDict.m4)
        let ft = match fs::metadata(&s) {
            Ok(m) => m.file_type(),
            Err(_) => continue,
        };
        if ft.is_dir() {
            if name == "polyMesh" {
                continue;
            }
            copy_tree(&s, &dst.join(&name))?;
        } else if ft.is_file() {
            let n = name.to_string_lossy().into_owned();
            if let Some(stem) = n.strip_suffix(".gz") {
                let mut out = Vec::new();
                flate2::read::GzDecoder::new(fs::File::open(&s)?).read_to_end(&mut out)?;
                fs::write(dst.join(stem), out)?;
            } else {
                fs::copy(&s, dst.join(&name))?;
            }
        }
    }
    Ok(())
}

/// Copy the case around a tutorial blockMeshDict into `dst` (gz files unpacked, no polyMesh,
/// our controlDict with writePrecision 17). Returns the dictionary path relative to `dst`.
pub fn prepare_case(dict: &Path, dst: &Path) -> std::io::Result<PathBuf> {
    let comps: Vec<_> = dict.components().collect();
    let si = comps
        .iter()
        .rposition(|c| c.as_os_str() == "system")
        .unwrap_or(comps.len() - 1);
    let case: PathBuf = comps[..si].iter().collect();
    let mut rel: PathBuf = comps[si..].iter().collect();
    if let Some(s) = rel.to_str().and_then(|s| s.strip_suffix(".gz")) {
        rel = PathBuf::from(s);
    }
    if dst.exists() {
        fs::remove_dir_all(dst)?;
    }
    copy_tree(&case, dst)?;
    fs::create_dir_all(dst.join("system"))?;
    fs::write(dst.join("system/controlDict"), CONTROL_DICT)?;
    Ok(rel)
}

/// Run Debian's blockMesh on `case` with `-dict rel`. Err holds the tail of the log.
pub fn run_debian(case: &Path, rel: &Path) -> Result<(), String> {
    let out = Command::new("/usr/bin/blockMesh")
        .arg("-dict")
        .arg(rel)
        .current_dir(case)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .map_err(|e| format!("cannot run blockMesh: {e}"))?;
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(())
    } else {
        let i = log
            .rfind("FOAM FATAL")
            .unwrap_or(log.len().saturating_sub(600));
        Err(log[i..].chars().take(600).collect())
    }
}

/// Debian's ascii polyMesh, as text fields.
#[derive(Debug, Default)]
pub struct AsciiMesh {
    pub points: Vec<[f64; 3]>,
    pub faces: Vec<Vec<u32>>,
    pub owner: Vec<u32>,
    pub neighbour: Vec<u32>,
    /// Per patch: name and the entries (keyword, value text) in file order.
    pub boundary: Vec<(String, Vec<(String, String)>)>,
    pub cell_zones: Vec<(String, Vec<u32>)>,
}

/// Tokens of a polyMesh list file after its FoamFile header: numbers, `(` and `)`.
fn body_tokens(text: &str) -> Vec<&str> {
    let start = text.find("FoamFile").unwrap_or(0);
    let start = start + text[start..].find('}').map_or(0, |k| k + 1);
    let mut out = Vec::new();
    for line in text[start..].lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while !rest.is_empty() {
            rest = rest.trim_start();
            if rest.is_empty() {
                break;
            }
            if rest.starts_with('(') || rest.starts_with(')') {
                out.push(&rest[..1]);
                rest = &rest[1..];
            } else {
                let n = rest
                    .find(|c: char| c == '(' || c == ')' || c.is_whitespace())
                    .unwrap_or(rest.len());
                out.push(&rest[..n]);
                rest = &rest[n..];
            }
        }
    }
    out
}

/// The elements of the top-level list `N ( ... )`: each element is its tokens without brackets
/// (`(x y z)` -> [x, y, z]; `4(a b c d)` -> [a, b, c, d]; `7` -> [7]).
fn list_items(text: &str) -> Result<Vec<Vec<&str>>, String> {
    let t = body_tokens(text);
    // uniform list N{v}
    if let Some(u) = t.iter().find(|x| x.contains('{')) {
        let (n, v) = u.split_once('{').unwrap_or(("0", "}"));
        let n: usize = n.parse().map_err(|e| format!("{e}"))?;
        return Ok(vec![vec![v.trim_end_matches('}')]; n]);
    }
    let mut i = 0;
    // skip to the count followed by '('
    while i + 1 < t.len() && !(t[i].bytes().all(|b| b.is_ascii_digit()) && t[i + 1] == "(") {
        i += 1;
    }
    if i + 1 >= t.len() {
        return Err("no list found".into());
    }
    let n: usize = t[i].parse().map_err(|e| format!("{e}"))?;
    i += 2;
    let mut items = Vec::with_capacity(n);
    while i < t.len() && t[i] != ")" {
        if t[i] == "(" {
            let mut item = Vec::new();
            i += 1;
            while i < t.len() && t[i] != ")" {
                item.push(t[i]);
                i += 1;
            }
            i += 1;
            items.push(item);
        } else if i + 1 < t.len() && t[i + 1] == "(" {
            let mut item = Vec::new();
            i += 2;
            while i < t.len() && t[i] != ")" {
                item.push(t[i]);
                i += 1;
            }
            i += 1;
            items.push(item);
        } else {
            items.push(vec![t[i]]);
            i += 1;
        }
    }
    if items.len() != n {
        return Err(format!("list of {n} has {} elements", items.len()));
    }
    Ok(items)
}

pub fn read_ascii_mesh(poly: &Path) -> Result<AsciiMesh, String> {
    let rd = |n: &str| fs::read_to_string(poly.join(n)).map_err(|e| format!("{n}: {e}"));
    let mut m = AsciiMesh::default();
    for v in list_items(&rd("points")?)? {
        if v.len() != 3 {
            return Err(format!("bad point {v:?}"));
        }
        let p: Vec<f64> = v.iter().map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        m.points.push([p[0], p[1], p[2]]);
    }
    for v in list_items(&rd("faces")?)? {
        let f: Vec<u32> = v.iter().map(|x| x.parse().unwrap_or(u32::MAX)).collect();
        m.faces.push(f);
    }
    for v in list_items(&rd("owner")?)? {
        m.owner
            .push(v[0].parse().map_err(|e| format!("owner: {e}"))?);
    }
    for v in list_items(&rd("neighbour")?)? {
        m.neighbour
            .push(v[0].parse().map_err(|e| format!("neighbour: {e}"))?);
    }
    let b = rd("boundary")?;
    let body = b.split_once("\n(\n").ok_or("boundary: no list")?.1;
    let mut cur: Option<(String, Vec<(String, String)>)> = None;
    for l in body.lines() {
        let t = l.trim();
        if t == "{" || t.is_empty() {
            continue;
        }
        if t == "}" {
            if let Some(c) = cur.take() {
                m.boundary.push(c);
            }
            continue;
        }
        if t == ")" {
            break;
        }
        match &mut cur {
            None => cur = Some((t.to_string(), Vec::new())),
            Some((_, e)) => {
                let (k, v) = t.split_once(char::is_whitespace).unwrap_or((t, ""));
                e.push((
                    k.to_string(),
                    v.trim().trim_end_matches(';').trim_end().to_string(),
                ));
            }
        }
    }
    if let Ok(cz) = rd("cellZones") {
        let t = body_tokens(&cz);
        let mut i = t
            .iter()
            .position(|x| *x == "(")
            .ok_or("cellZones: no list")?
            + 1;
        while i < t.len() && t[i] != ")" {
            let name = t[i].to_string();
            while i < t.len() && t[i] != "cellLabels" {
                i += 1;
            }
            while i < t.len() && t[i] != "(" {
                i += 1;
            }
            i += 1;
            let mut labels = Vec::new();
            while i < t.len() && t[i] != ")" {
                labels.push(t[i].parse().map_err(|e| format!("cellZones: {e}"))?);
                i += 1;
            }
            while i < t.len() && t[i] != "}" {
                i += 1;
            }
            i += 1;
            m.cell_zones.push((name, labels));
        }
    }
    Ok(m)
}

/// Compare our mesh with Debian's; Err describes the first difference. Points are compared to
/// `tol` relative to the bounding-box size.
pub fn compare(ours: &PolyMesh, deb: &AsciiMesh, tol: f64) -> Result<(), String> {
    if ours.points.len() != deb.points.len() {
        return Err(format!(
            "nPoints: ours {} Debian {}",
            ours.points.len(),
            deb.points.len()
        ));
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &deb.points {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let size = (0..3)
        .map(|c| (hi[c] - lo[c]).powi(2))
        .sum::<f64>()
        .sqrt()
        .max(1e-300);
    for (i, (a, b)) in ours.points.iter().zip(&deb.points).enumerate() {
        let d = ((a.x - b[0]).powi(2) + (a.y - b[1]).powi(2) + (a.z - b[2]).powi(2)).sqrt();
        if d > tol * size {
            return Err(format!(
                "point {i}: ours ({} {} {}) Debian ({} {} {}) (|d|/size = {:e})",
                a.x,
                a.y,
                a.z,
                b[0],
                b[1],
                b[2],
                d / size
            ));
        }
    }
    if ours.faces.len() != deb.faces.len() {
        return Err(format!(
            "nFaces: ours {} Debian {}",
            ours.faces.len(),
            deb.faces.len()
        ));
    }
    for (i, f) in deb.faces.iter().enumerate() {
        if ours.faces.get(i) != f.as_slice() {
            return Err(format!(
                "face {i}: ours {:?} Debian {:?}",
                ours.faces.get(i),
                f
            ));
        }
    }
    if ours.owner != deb.owner {
        let i = ours.owner.iter().zip(&deb.owner).position(|(a, b)| a != b);
        return Err(format!(
            "owner differs (len {} vs {}, first at {i:?})",
            ours.owner.len(),
            deb.owner.len()
        ));
    }
    if ours.neighbour != deb.neighbour {
        let i = ours
            .neighbour
            .iter()
            .zip(&deb.neighbour)
            .position(|(a, b)| a != b);
        return Err(format!(
            "neighbour differs (len {} vs {}, first at {i:?})",
            ours.neighbour.len(),
            deb.neighbour.len()
        ));
    }
    let ob = boundary_entries(ours);
    if ob != deb.boundary {
        return Err(format!(
            "boundary differs:\n ours   {ob:?}\n Debian {:?}",
            deb.boundary
        ));
    }
    let oz: Vec<(String, Vec<u32>)> = ours
        .cell_zones
        .iter()
        .map(|z| (z.name.clone(), z.labels.clone()))
        .collect();
    if oz != deb.cell_zones {
        return Err(format!(
            "cellZones differ: ours {:?} Debian {:?}",
            oz.iter().map(|z| (&z.0, z.1.len())).collect::<Vec<_>>(),
            deb.cell_zones
                .iter()
                .map(|z| (&z.0, z.1.len()))
                .collect::<Vec<_>>()
        ));
    }
    Ok(())
}

/// Our patches as (name, entries) in the order Debian's boundary file has them.
pub fn boundary_entries(m: &PolyMesh) -> Vec<(String, Vec<(String, String)>)> {
    m.patches
        .iter()
        .map(|p| {
            let mut e = vec![("type".to_string(), p.patch_type.clone())];
            if let Some(pt) = &p.physical_type {
                e.push(("physicalType".into(), pt.clone()));
            }
            if !p.in_groups.is_empty() {
                e.push((
                    "inGroups".into(),
                    format!("{}({})", p.in_groups.len(), p.in_groups.join(" ")),
                ));
            }
            e.push(("nFaces".into(), p.n_faces.to_string()));
            e.push(("startFace".into(), p.start_face.to_string()));
            let before = ["matchTolerance", "transform"];
            for (k, v) in p.extra.iter().filter(|(k, _)| before.contains(&k.as_str())) {
                e.push((k.clone(), v.clone()));
            }
            if let Some(n) = &p.neighbour_patch {
                e.push(("neighbourPatch".into(), n.clone()));
            }
            for (k, v) in p
                .extra
                .iter()
                .filter(|(k, _)| !before.contains(&k.as_str()))
            {
                e.push((k.clone(), v.clone()));
            }
            (p.name.clone(), e)
        })
        .collect()
}
