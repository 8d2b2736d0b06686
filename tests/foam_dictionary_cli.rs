//! `rarefoam foamDictionary` from the command line: output, options, exit status.

use std::process::Command;

fn rarefoam(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rarefoam"))
        .args(args)
        .output()
        .expect("run rarefoam");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn fixture() -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("system")).unwrap();
    std::fs::write(dir.path().join("system/common"), "tol 1e-06;\n").unwrap();
    let f = dir.path().join("system/fvSolution");
    std::fs::write(
        &f,
        "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object fvSolution;\n}\n\
         #include \"common\"\nsolvers\n{\n    p { solver GAMG; tolerance $tol; }\n    \"(U|k)\" { solver PBiCG; }\n    \
         pFinal { $p; relTol 0; }\n}\nPIMPLE { nCorrectors 2; }\n",
    )
    .unwrap();
    let p = f.to_string_lossy().into_owned();
    (dir, p)
}

#[test]
fn whole_dictionary_expanded_with_banner() {
    let (_d, f) = fixture();
    let (ok, out, err) = rarefoam(&["foamDictionary", &f]);
    assert!(ok, "{err}");
    assert!(
        out.starts_with("/*--------------------------------*- C++ -*"),
        "{out}"
    );
    assert!(
        out.contains(&format!(
            "//\n// \"{f}\"\n//\nFoamFile\n{{\n    version         2;\n"
        )),
        "{out}"
    );
    assert!(out.contains("tol             1e-06;\n\nsolvers\n{\n    p\n    {\n        solver          GAMG;\n        tolerance       1e-06;\n    }\n"), "{out}");
    assert!(out.contains("    pFinal\n    {\n        solver          GAMG;\n        tolerance       1e-06;\n        relTol          0;\n    }\n"), "{out}");
    assert!(
        out.ends_with(
            "}\n// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n"
        ),
        "{out}"
    );
}

#[test]
fn entry_value_keywords() {
    let (_d, f) = fixture();
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "solvers/p/solver", &f]).1,
        "solver          GAMG;\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "solvers.p.solver", "-value", &f]).1,
        "GAMG\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "solvers/U/solver", "-value", &f]).1,
        "PBiCG\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "PIMPLE", &f]).1,
        "PIMPLE\n{\n    nCorrectors     2;\n}\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "PIMPLE", "-value", &f]).1,
        "\n{\n    nCorrectors     2;\n}\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-keywords", &f]).1,
        "FoamFile\ntol\nsolvers\nPIMPLE\n"
    );
    assert_eq!(
        rarefoam(&["foamDictionary", "-entry", "solvers", "-keywords", &f]).1,
        "p\n\"(U|k)\"\npFinal\n"
    );
}

#[test]
fn errors_exit_non_zero_with_a_clear_message() {
    let (_d, f) = fixture();
    let (ok, out, err) = rarefoam(&["foamDictionary", "-entry", "solvers/nothere", &f]);
    assert!(!ok && out.is_empty());
    assert!(
        err.contains("cannot find entry 'solvers/nothere'")
            && err.contains("keywords in 'solvers': p, \"(U|k)\", pFinal"),
        "{err}"
    );
    let (ok, _, err) = rarefoam(&[
        "foamDictionary",
        "-entry",
        "PIMPLE/nCorrectors",
        "-keywords",
        &f,
    ]);
    assert!(
        !ok && err.contains("is a value, not a sub-dictionary"),
        "{err}"
    );
    let (ok, _, err) = rarefoam(&["foamDictionary", "/nonexistent/dict"]);
    assert!(
        !ok && err.contains("/nonexistent/dict") && err.contains("not found"),
        "{err}"
    );
}
