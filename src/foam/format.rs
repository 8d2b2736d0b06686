//! Number formatting as OpenFOAM's ascii streams write it (C++ ostream, default float field).

/// Format a scalar like `std::ostream << std::setprecision(precision) << x` (that is, C's `%.{p}g`):
/// `0`, `0.1`, `1e-05`, `1.5e+10`, `-0`, `inf`, `nan`.
pub fn fmt_scalar(x: f64, precision: usize) -> String {
    let p = precision.max(1);
    if x.is_nan() {
        return "nan".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0" } else { "0" }.to_string();
    }
    // Round to p significant digits first; the exponent of the rounded value decides the style.
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').expect("exponent in {:e} output");
    let exp: i32 = exp.parse().expect("integer exponent");
    if exp < -4 || exp >= p as i32 {
        let m = strip_zeros(mantissa);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", exp.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        strip_zeros(&format!("{:.*}", decimals, x)).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The banner and `FoamFile` header that OpenFOAM v1912 writes at the top of every file, followed by
/// the separator line and one blank line. `location` is written quoted when given; a binary file
/// gets the `arch` entry (`"LSB;label=32;scalar=64"`) right after `class`, as `IOobject::writeHeader` does; `note` is written before `location` as
/// OpenFOAM does for `owner`/`neighbour`.
pub fn foam_header(
    class: &str,
    location: Option<&str>,
    object: &str,
    binary: bool,
    note: Option<&str>,
) -> String {
    let mut s = String::from(BANNER);
    s.push_str("FoamFile\n{\n    version     2.0;\n");
    s.push_str(&format!(
        "    format      {};\n",
        if binary { "binary" } else { "ascii" }
    ));
    s.push_str(&format!("    class       {class};\n"));
    if binary {
        s.push_str("    arch        \"LSB;label=32;scalar=64\";\n");
    }
    if let Some(n) = note {
        s.push_str(&format!("    note        \"{n}\";\n"));
    }
    if let Some(l) = location {
        s.push_str(&format!("    location    \"{l}\";\n"));
    }
    s.push_str(&format!("    object      {object};\n}}\n"));
    s.push_str(SEPARATOR);
    s.push_str("\n\n");
    s
}

/// The closing line OpenFOAM writes at the end of a file (after one blank line).
pub const FOOTER: &str =
    "\n\n// ************************************************************************* //\n";

pub const BANNER: &str = r"/*--------------------------------*- C++ -*----------------------------------*\
| =========                 |                                                 |
| \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox           |
|  \\    /   O peration     | Version:                                        |
|   \\  /    A nd           | Website:  www.openfoam.com                      |
|    \\/     M anipulation  |                                                 |
\*---------------------------------------------------------------------------*/
";

pub const SEPARATOR: &str =
    "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //";

#[cfg(test)]
mod tests {
    use super::fmt_scalar;

    #[test]
    fn matches_printf_g() {
        let cases = [
            (0.0, 6, "0"),
            (-0.0, 6, "-0"),
            (0.1, 6, "0.1"),
            (1e-5, 6, "1e-05"),
            (0.0001, 6, "0.0001"),
            (123456.0, 6, "123456"),
            (1234567.0, 6, "1.23457e+06"),
            (-2.5e-7, 6, "-2.5e-07"),
            (0.30000000000000004, 6, "0.3"),
            (0.30000000000000004, 17, "0.30000000000000004"),
            (999999.5, 6, "1e+06"),
            (1e100, 6, "1e+100"),
            (3.0, 1, "3"),
        ];
        for (x, p, want) in cases {
            assert_eq!(fmt_scalar(x, p), want, "{x} at precision {p}");
        }
    }
}
