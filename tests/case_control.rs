//! The case directory and system/controlDict: typed reading, clear errors, start time per
//! startFrom, and the time names of a run against the directories Debian's OpenFOAM creates.

#[path = "common/fields.rs"]
mod fields_common;

use fields_common::*;
use rarefoam::foam::case::{
    list_times, write_time_dict, Case, RunTime, StartFrom, StopAt, TimeFormat, TimeWriter,
    WriteControl, WriteFormat,
};
use std::fs;
use std::path::Path;

const BASE: &str = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object controlDict;\n}\n\
application     dsmcFoam;\nstartFrom       startTime;\nstartTime       0;\nstopAt          endTime;\n\
endTime         1e-3;\ndeltaT          1e-6;\nwriteControl    runTime;\nwriteInterval   1e-4;\n\
purgeWrite      0;\nwriteFormat     ascii;\nwritePrecision  10;\nwriteCompression off;\n\
timeFormat      general;\ntimePrecision   6;\nrunTimeModifiable true;\nadjustTimeStep  no;\n";

fn case_with(control: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("c");
    fs::create_dir_all(case.join("system")).unwrap();
    fs::write(case.join("system/controlDict"), control).unwrap();
    (d, case)
}

fn open_err(control: &str) -> String {
    let (_d, case) = case_with(control);
    Case::open(&case).unwrap_err().to_string()
}

#[test]
fn reads_the_dsmc_tutorial_control_dict() {
    let (_d, case) = case_with(BASE);
    let c = Case::open(&case).unwrap_or_else(|e| panic!("{e}"));
    let cd = &c.control;
    assert_eq!(cd.application.as_deref(), Some("dsmcFoam"));
    assert_eq!(cd.start_from, StartFrom::StartTime);
    assert_eq!(cd.stop_at, StopAt::EndTime);
    assert_eq!(
        (cd.end_time, cd.delta_t, cd.write_interval),
        (1e-3, 1e-6, 1e-4)
    );
    assert_eq!(cd.write_control, WriteControl::RunTime);
    assert_eq!(cd.write_format, WriteFormat::Ascii);
    assert_eq!((cd.write_precision, cd.time_precision), (10, 6));
    assert_eq!(cd.time_format, TimeFormat::General);
    assert!(!cd.write_compression && cd.run_time_modifiable);
    assert!(cd.warnings.is_empty());
    assert!(!cd.adjust_time_step && cd.max_co.is_none());
}

#[test]
fn unknown_choices_list_the_valid_ones() {
    let e = open_err(&BASE.replace("writeControl    runTime;", "writeControl    runtime;"));
    assert!(e.contains("writeControl") && e.contains("runtime"), "{e}");
    assert!(
        e.contains("timeStep, runTime, adjustableRunTime, adjustable, none"),
        "{e}"
    );
    assert!(e.contains("controlDict:"), "{e}");

    let e = open_err(&BASE.replace("timeFormat      general;", "timeFormat      short;"));
    assert!(e.contains("general, fixed, scientific"), "{e}");
    let e = open_err(&BASE.replace("stopAt          endTime;", "stopAt          never;"));
    assert!(
        e.contains("endTime, writeNow, noWriteNow, nextWrite"),
        "{e}"
    );
    let e = open_err(&BASE.replace("startFrom       startTime;", "startFrom       first;"));
    assert!(e.contains("firstTime, startTime, latestTime"), "{e}");
    let e = open_err(&BASE.replace("writeCompression off;", "writeCompression maybe;"));
    assert!(e.contains("compressed, uncompressed"), "{e}");
    let e = open_err(&BASE.replace("writeFormat     ascii;", "writeFormat     text;"));
    assert!(e.contains("ascii, binary"), "{e}");
}

#[test]
fn missing_and_bad_values_name_the_key() {
    let e = open_err(&BASE.replace("endTime         1e-3;\n", ""));
    assert!(e.contains("endTime") && e.contains("missing"), "{e}");
    let e = open_err(&BASE.replace("deltaT          1e-6;\n", ""));
    assert!(e.contains("deltaT") && e.contains("missing"), "{e}");
    let e = open_err(&BASE.replace("startTime       0;\n", ""));
    assert!(e.contains("startTime"), "{e}");
    let e = open_err(&BASE.replace("deltaT          1e-6;", "deltaT          -1e-6;"));
    assert!(e.contains("deltaT") && e.contains("positive"), "{e}");
    let e = open_err(&BASE.replace("writeControl    runTime;", "writeControl    cpuTime;"));
    assert!(e.contains("cpuTime") && e.contains("not supported"), "{e}");
    let e = open_err(&BASE.replace("writeControl    runTime;", "writeControl    timeStep;"));
    assert!(
        e.contains("writeInterval") && e.contains("whole number"),
        "{e}"
    );
    let e = open_err(&BASE.replace("timePrecision   6;", "timePrecision   30;"));
    assert!(e.contains("timePrecision") && e.contains("1 to 18"), "{e}");
    let e = open_err(&BASE.replace("endTime         1e-3;", "endTime         soon;"));
    assert!(e.contains("endTime") && e.contains("number"), "{e}");
}

#[test]
fn openfoam_aliases() {
    // `adjustable` is v1912's short name of adjustableRunTime (176 of the tutorials use it).
    let (_d, case) =
        case_with(&BASE.replace("writeControl    runTime;", "writeControl    adjustable;"));
    assert_eq!(
        Case::open(&case).unwrap().control.write_control,
        WriteControl::AdjustableRunTime
    );
    let (_d, case) = case_with(&BASE.replace("writeCompression off;", "writeCompression no;"));
    assert!(!Case::open(&case).unwrap().control.write_compression);
    let (_d, case) = case_with(&BASE.replace("writeControl    runTime;", "writeControl    none;"));
    let c = Case::open(&case).unwrap();
    assert_eq!(c.control.write_control, WriteControl::None);
    let mut rt = RunTime::new(&c.control, 0.0, 0);
    let mut writes = 0;
    while rt.running() {
        rt.advance();
        writes += rt.is_write_time() as usize;
    }
    assert_eq!(writes, 0);
}

#[test]
fn binary_disables_compression_with_a_note() {
    let (_d, case) = case_with(
        &BASE
            .replace("writeFormat     ascii;", "writeFormat     binary;")
            .replace("writeCompression off;", "writeCompression on;"),
    );
    let c = Case::open(&case).unwrap();
    assert!(c.control.write_compression);
    assert!(!c.control.write_options().compress);
    assert_eq!(c.control.warnings.len(), 1);
}

#[test]
fn open_errors() {
    let d = tempfile::tempdir().unwrap();
    let e = Case::open(&d.path().join("nope")).unwrap_err().to_string();
    assert!(e.contains("does not exist"), "{e}");
    let e = Case::open(d.path()).unwrap_err().to_string();
    assert!(e.contains("system/controlDict is missing"), "{e}");
}

#[test]
fn latest_time_start_reads_uniform_time() {
    let (_d, case) =
        case_with(&BASE.replace("startFrom       startTime;", "startFrom       latestTime;"));
    for t in ["0", "0.orig", "constant", "5e-05"] {
        fs::create_dir_all(case.join(t)).unwrap();
    }
    let c = Case::open(&case).unwrap();
    // Write 1e-4 the way a run would: index 100.
    let mut rt = RunTime::new(&c.control, 0.0, 0);
    for _ in 0..100 {
        rt.advance();
    }
    assert!(rt.is_write_time());
    assert_eq!(rt.name(), "0.0001");
    let w = TimeWriter::begin(&case, rt.name()).unwrap();
    write_time_dict(&w, &rt, 10).unwrap();
    w.commit().unwrap();
    let names: Vec<_> = list_times(&case)
        .unwrap()
        .into_iter()
        .map(|i| i.name)
        .collect();
    assert_eq!(names, ["0", "5e-05", "0.0001"]);
    let start = RunTime::start(&Case::open(&case).unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(start.name(), "0.0001");
    assert_eq!(start.index(), 100);
    // The stored value (the accumulated one), not the name's: the run continues exactly.
    assert_eq!(start.value(), rt.value());
    assert!((start.value() - 1e-4).abs() < 1e-15);
}

#[test]
fn start_in_fixed_format_reads_the_zero_directory() {
    let (_d, case) = case_with(&BASE.replace("timeFormat      general;", "timeFormat      fixed;"));
    fs::create_dir_all(case.join("0")).unwrap();
    let rt = RunTime::start(&Case::open(&case).unwrap()).unwrap();
    assert_eq!(rt.name(), "0.000000");
    assert_eq!(rt.start_dir(), Some("0"));
}

#[test]
fn start_finds_a_directory_written_with_more_precision() {
    let (_d, case) = case_with(
        &BASE
            .replace("startFrom       startTime;", "startFrom       latestTime;")
            .replace("deltaT          1e-6;", "deltaT          1e-7;"),
    );
    fs::create_dir_all(case.join("1.0000001")).unwrap();
    let rt = RunTime::start(&Case::open(&case).unwrap()).unwrap();
    assert_eq!(rt.name(), "1.0000001");
    assert_eq!(rt.start_dir(), Some("1.0000001"));
    // Debian's icoFoam on this case: "Increasing the timePrecision from 6 to 16 to support the
    // formatting of the current time directory 1.0000001" (the loop goes down from 18 and keeps
    // the lowest precision before the name stops changing).
    assert_eq!(rt.precision(), 16);
}

/// The names of the time directories a dsmcFoam-like controlDict produces, against Debian's
/// icoFoam on a tiny case with the same time settings (icoFoam runs in milliseconds).
#[test]
fn time_names_match_openfoam_runs() {
    if !openfoam_tool("icoFoam") || !openfoam_tool("blockMesh") {
        return;
    }
    // (name, startTime, deltaT, steps, timeFormat, timePrecision, writeControl, writeInterval)
    type Run<'a> = (&'a str, f64, f64, usize, &'a str, usize, &'a str, f64);
    let cases: &[Run] = &[
        ("a", 0.0, 0.1, 5, "general", 6, "timeStep", 1.0),
        ("b", 0.0, 1e-5, 3, "general", 6, "timeStep", 1.0),
        ("c", 1.0, 1e-7, 3, "general", 6, "timeStep", 1.0),
        ("d", 0.0, 1.0 / 3.0, 4, "general", 6, "timeStep", 1.0),
        ("e", 0.0, 2.5e-7, 3, "fixed", 6, "timeStep", 1.0),
        ("f", 0.0, 0.003, 12, "general", 6, "runTime", 0.01),
        ("g", 0.0, 0.1, 3, "scientific", 3, "timeStep", 1.0),
        ("h", 0.0, 1e5, 11, "general", 6, "timeStep", 2.0),
    ];
    let d = tempfile::tempdir().unwrap();
    for &(name, start, dt, n, tf, tp, wc, wi) in cases {
        let case = d.path().join(name);
        let end = start + n as f64 * dt + 0.1 * dt;
        write_box_case(&case, "");
        let cd = case.join("system/controlDict");
        let text = fs::read_to_string(&cd).unwrap();
        let mut kept: Vec<&str> = text
            .lines()
            .filter(|l| {
                ![
                    "startTime",
                    "endTime",
                    "deltaT",
                    "writeControl",
                    "writeInterval",
                    "timeFormat",
                    "timePrecision",
                    "application",
                ]
                .iter()
                .any(|k| l.starts_with(&format!("{k} ")))
            })
            .collect();
        let extra = format!(
            "application icoFoam;\nstartTime {start:?};\nendTime {end:?};\ndeltaT {dt:?};\n\
             writeControl {wc};\nwriteInterval {wi:?};\ntimeFormat {tf};\ntimePrecision {tp};"
        );
        kept.push(&extra);
        fs::write(&cd, kept.join("\n") + "\n").unwrap();
        write_zero_fields(&case, start);
        run_tool(&case, "blockMesh", &[]);
        run_tool(&case, "icoFoam", &[]);

        let ours_case = Case::open(&case).unwrap_or_else(|e| panic!("{e}"));
        let mut rt = RunTime::new(&ours_case.control, start, 0);
        let mut ours = Vec::new();
        while rt.running() {
            rt.advance();
            if rt.is_write_time() {
                ours.push(rt.name().to_string());
            }
        }
        // The directories icoFoam wrote (the start directory is ours).
        let start_dir = rarefoam::foam::format::fmt_scalar(start, 6);
        let theirs: Vec<String> = list_times(&case)
            .unwrap()
            .into_iter()
            .map(|i| i.name)
            .filter(|n| *n != start_dir)
            .collect();
        assert_eq!(ours, theirs, "case {name}: dt {dt}, {tf} {tp}, {wc} {wi}");
    }
}

/// U and p for icoFoam on the box, at rest (so any time step is stable).
fn write_zero_fields(case: &Path, start: f64) {
    let t = rarefoam::foam::format::fmt_scalar(start, 6);
    let dir = case.join(&t);
    fs::create_dir_all(&dir).unwrap();
    let hdr = |class: &str, obj: &str| {
        format!("FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    object {obj};\n}}\n")
    };
    fs::write(
        dir.join("U"),
        hdr("volVectorField", "U")
            + "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n    \".*\"\n    {\n        type fixedValue;\n        value uniform (0 0 0);\n    }\n}\n",
    )
    .unwrap();
    fs::write(
        dir.join("p"),
        hdr("volScalarField", "p")
            + "dimensions [0 2 -2 0 0 0 0];\ninternalField uniform 0;\nboundaryField\n{\n    \".*\"\n    {\n        type zeroGradient;\n    }\n}\n",
    )
    .unwrap();
    let tp = case.join("constant/transportProperties");
    fs::create_dir_all(tp.parent().unwrap()).unwrap();
    fs::write(tp, hdr("dictionary", "transportProperties") + "nu 0.01;\n").unwrap();
    fs::write(
        case.join("system/fvSolution"),
        hdr("dictionary", "fvSolution")
            + "solvers\n{\n    p { solver PCG; preconditioner DIC; tolerance 1e-06; relTol 0.05; }\n    \
               pFinal { $p; relTol 0; }\n    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }\n}\n\
               PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }\n",
    )
    .unwrap();
    fs::write(
        case.join("system/fvSchemes"),
        hdr("dictionary", "fvSchemes")
            + "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; grad(p) Gauss linear; }\n\
               divSchemes { default none; div(phi,U) Gauss linear; }\nlaplacianSchemes { default Gauss linear corrected; }\n\
               interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n",
    )
    .unwrap();
}

#[test]
fn run_time_modifiable_stop_at_write_now() {
    let (_d, case) = case_with(
        &BASE
            .replace("writeControl    runTime;", "writeControl    timeStep;")
            .replace("writeInterval   1e-4;", "writeInterval   1000;"),
    );
    let mut c = Case::open(&case).unwrap();
    let mut rt = RunTime::new(&c.control, 0.0, 0);
    assert!(!c.reread_control_if_modified().unwrap(), "not modified yet");
    for _ in 0..3 {
        rt.advance();
        assert!(!rt.is_write_time());
    }
    // The user edits controlDict during the run.
    let cd = case.join("system/controlDict");
    let text = fs::read_to_string(&cd).unwrap();
    fs::write(
        &cd,
        text.replace("stopAt          endTime;", "stopAt          writeNow;"),
    )
    .unwrap();
    fs::File::options()
        .write(true)
        .open(&cd)
        .unwrap()
        .set_modified(std::time::SystemTime::now() + std::time::Duration::from_secs(2))
        .unwrap();
    assert!(c.reread_control_if_modified().unwrap());
    assert_eq!(c.control.stop_at, StopAt::WriteNow);
    rt.apply_control(&c.control);
    rt.advance();
    assert!(rt.is_write_time(), "writeNow writes the next time");
    assert!(!rt.running(), "and stops");
    assert_eq!(rt.name(), "4e-06");

    // A broken edit is an error, and the old settings stay.
    fs::write(
        &cd,
        text.replace("stopAt          endTime;", "stopAt          later;"),
    )
    .unwrap();
    fs::File::options()
        .write(true)
        .open(&cd)
        .unwrap()
        .set_modified(std::time::SystemTime::now() + std::time::Duration::from_secs(4))
        .unwrap();
    let e = c.reread_control_if_modified().unwrap_err().to_string();
    assert!(e.contains("later") && e.contains("writeNow"), "{e}");
    assert_eq!(c.control.stop_at, StopAt::WriteNow);
}

#[test]
fn write_time_is_atomic_and_purges_after_commit() {
    use rarefoam::foam::field_io::VolField;
    let (_d, case) = case_with(
        &BASE
            .replace("writeControl    runTime;", "writeControl    timeStep;")
            .replace("writeInterval   1e-4;", "writeInterval   2;")
            .replace("purgeWrite      0;", "purgeWrite      2;")
            .replace("endTime         1e-3;", "endTime         1e-5;"),
    );
    fs::create_dir_all(case.join("0")).unwrap();
    let c = Case::open(&case).unwrap();
    let mut rt = RunTime::new(&c.control, 0.0, 0);
    let t = VolField::scalar("T", [0., 0., 0., 1., 0., 0., 0.], vec![1.0, 2.0]);
    let mut written = Vec::new();
    while rt.running() {
        rt.advance();
        if rt.is_write_time() {
            c.write_time(&mut rt, &[&t], &[]).unwrap();
            written.push(rt.name().to_string());
            // Never more than purgeWrite times from this run, and the initial time stays.
            let names: Vec<_> = list_times(&case)
                .unwrap()
                .into_iter()
                .map(|i| i.name)
                .collect();
            assert!(names.len() <= 3, "{names:?}");
            assert_eq!(names[0], "0");
            assert_eq!(names.last().unwrap(), rt.name());
        }
    }
    assert_eq!(written, ["2e-06", "4e-06", "6e-06", "8e-06", "1e-05"]);
    let names: Vec<_> = list_times(&case)
        .unwrap()
        .into_iter()
        .map(|i| i.name)
        .collect();
    assert_eq!(names, ["0", "8e-06", "1e-05"]);
    assert!(case.join("1e-05/T").is_file() && case.join("1e-05/uniform/time").is_file());
    // No hidden leftovers.
    let hidden: Vec<_> = fs::read_dir(&case)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
}

#[test]
fn a_write_interrupted_by_a_panic_leaves_no_visible_time() {
    let (_d, case) = case_with(BASE);
    let root = case.clone();
    let r = std::panic::catch_unwind(move || {
        let w = TimeWriter::begin(&root, "0.5").unwrap();
        w.write_file("U", b"partial", false).unwrap();
        panic!("simulated crash in the middle of writing");
    });
    assert!(r.is_err());
    assert!(!case.join("0.5").exists());
    assert!(list_times(&case).unwrap().is_empty());
    // A crashed process (no unwinding) leaves a hidden directory that no reader lists; the next
    // write of that time clears it.
    fs::create_dir_all(case.join(".0.5.tmp-99999/lagrangian")).unwrap();
    assert!(list_times(&case).unwrap().is_empty());
    let w = TimeWriter::begin(&case, "0.5").unwrap();
    w.write_file("U", b"complete", false).unwrap();
    w.commit().unwrap();
    assert!(!case.join(".0.5.tmp-99999").exists());
    assert_eq!(fs::read(case.join("0.5/U")).unwrap(), b"complete");
}

/// adjustableRunTime with a solver that grows its time step (pimpleFoam's setDeltaT with the
/// Courant number 0 of a fluid at rest: x1.2 a step, up to maxDeltaT): the time steps are
/// stretched and shrunk to land on the write times exactly as OpenFOAM's Time::adjustDeltaT
/// does; written times and their uniform/time deltaT compared with Debian's pimpleFoam.
#[test]
fn adjustable_run_time_matches_pimple_foam() {
    if !openfoam_tool("pimpleFoam") || !openfoam_tool("blockMesh") {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("adj");
    write_box_case(&case, "");
    write_zero_fields(&case, 0.0);
    let hdr = |obj: &str| {
        format!("FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object {obj};\n}}\n")
    };
    let cd = hdr("controlDict")
        + "application pimpleFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n\
           endTime 0.05;\ndeltaT 0.001;\nwriteControl adjustable;\nwriteInterval 0.01;\n\
           purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\n\
           timeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n\
           adjustTimeStep yes;\nmaxCo 1;\nmaxDeltaT 0.0042;\n";
    fs::write(case.join("system/controlDict"), cd).unwrap();
    fs::write(
        case.join("system/fvSolution"),
        hdr("fvSolution")
            + "solvers\n{\n    p { solver PCG; preconditioner DIC; tolerance 1e-06; relTol 0; }\n    \
               pFinal { $p; }\n    \"U|UFinal\" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }\n}\n\
               PIMPLE { nOuterCorrectors 1; nCorrectors 1; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }\n",
    )
    .unwrap();
    fs::write(
        case.join("system/fvSchemes"),
        hdr("fvSchemes")
            + "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n\
               divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }\n\
               laplacianSchemes { default Gauss linear corrected; }\n\
               interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n",
    )
    .unwrap();
    fs::write(
        case.join("constant/transportProperties"),
        hdr("transportProperties") + "transportModel Newtonian;\nnu 0.01;\n",
    )
    .unwrap();
    fs::write(
        case.join("constant/turbulenceProperties"),
        hdr("turbulenceProperties") + "simulationType laminar;\n",
    )
    .unwrap();
    run_tool(&case, "blockMesh", &[]);
    run_tool(&case, "pimpleFoam", &[]);

    let c = Case::open(&case).unwrap();
    assert!(c.control.adjust_time_step);
    assert_eq!(
        (c.control.max_co, c.control.max_delta_t),
        (Some(1.0), Some(0.0042))
    );
    let mut rt = RunTime::new(&c.control, 0.0, 0);
    let mut ours = Vec::new();
    while rt.running() {
        // pimpleFoam's setDeltaT: deltaTFact = min(min(maxCo/SMALL, ...), 1.2) = 1.2.
        rt.set_delta_t_adjusted((1.2 * rt.delta_t()).min(0.0042));
        rt.advance();
        if rt.is_write_time() {
            ours.push((rt.name().to_string(), rt.index(), rt.delta_t()));
        }
    }
    let mut theirs = Vec::new();
    for t in list_times(&case)
        .unwrap()
        .into_iter()
        .filter(|t| t.name != "0")
    {
        let d = rarefoam::foam::Dict::read(&case.join(&t.name).join("uniform/time")).unwrap();
        theirs.push((
            t.name.clone(),
            d.lookup::<i64>("index").unwrap(),
            d.lookup::<f64>("deltaT").unwrap(),
        ));
    }
    eprintln!("ours {ours:?}\ntheirs {theirs:?}");
    assert_eq!(ours.len(), theirs.len(), "ours {ours:?}\ntheirs {theirs:?}");
    for (o, t) in ours.iter().zip(&theirs) {
        assert_eq!((&o.0, o.1), (&t.0, t.1), "ours {ours:?}\ntheirs {theirs:?}");
        // deltaT is written with writePrecision 10.
        assert!((o.2 - t.2).abs() <= 1e-9 * t.2, "{o:?} vs {t:?}");
    }
    assert_eq!(
        theirs.iter().map(|t| t.0.as_str()).collect::<Vec<_>>(),
        ["0.01", "0.02", "0.03", "0.04", "0.05"]
    );
}

#[test]
fn rewriting_a_time_swaps_it_in_whole() {
    let (_d, case) = case_with(BASE);
    let w = TimeWriter::begin(&case, "0.001").unwrap();
    w.write_file("a", b"old a", false).unwrap();
    w.write_file("b", b"old b", false).unwrap();
    w.commit().unwrap();
    let w = TimeWriter::begin(&case, "0.001").unwrap();
    w.write_file("a", b"new a", false).unwrap();
    w.commit().unwrap();
    assert_eq!(fs::read(case.join("0.001/a")).unwrap(), b"new a");
    // Files not rewritten are carried over, as OpenFOAM keeps them.
    assert_eq!(fs::read(case.join("0.001/b")).unwrap(), b"old b");
    let hidden: Vec<_> = fs::read_dir(&case)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "staging left behind: {hidden:?}");
}

#[test]
fn a_run_recovers_what_a_killed_write_left() {
    let (_d, case) = case_with(BASE);
    // Killed between the two renames of a rewrite: the old copy of 0.002 is all there is.
    fs::create_dir_all(case.join(".0.002.old-999999")).unwrap();
    fs::write(case.join(".0.002.old-999999/rhoN"), "x").unwrap();
    // Killed while staging 0.003: nothing visible, a staging folder left.
    fs::create_dir_all(case.join(".0.003.tmp-999998")).unwrap();
    // Killed while deleting a purged time.
    fs::create_dir_all(case.join(".0.001.purge-999995")).unwrap();
    // Killed after the swap, before removing the old copy.
    fs::create_dir_all(case.join("0.004")).unwrap();
    fs::create_dir_all(case.join(".0.004.old-999997")).unwrap();
    // Not ours: left alone.
    fs::create_dir_all(case.join(".git.old-1")).unwrap();
    let c = Case::open(&case).unwrap();
    // Reading the case changes nothing.
    assert!(case.join(".0.002.old-999999").is_dir());
    let notes = c.recover_interrupted_writes().unwrap();
    assert_eq!(notes.len(), 4, "{notes:?}");
    assert!(!case.join(".0.001.purge-999995").exists());
    assert_eq!(fs::read(case.join("0.002/rhoN")).unwrap(), b"x");
    assert!(!case.join(".0.003.tmp-999998").exists());
    assert!(case.join("0.004").is_dir() && !case.join(".0.004.old-999997").exists());
    assert!(case.join(".git.old-1").is_dir());
    // RunTime::start does the same and reports it among its warnings.
    fs::create_dir_all(case.join(".0.005.tmp-999996")).unwrap();
    let mut rt = RunTime::start(&Case::open(&case).unwrap()).unwrap();
    let w = rt.take_warnings();
    assert!(w.iter().any(|l| l.contains(".0.005.tmp-999996")), "{w:?}");
}
