//! Unit tests of the FoamFile parser: one per feature and per error.

#[path = "common/parser.rs"]
mod parser_common;
use parser_common::*;
use rarefoam::foam::{Dict, ValueKind};
use std::path::Path;

const HEADER: &str = "/*--- banner ---*\\\n\\*---*/\nFoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object test;\n}\n// * * * //\n";

#[test]
fn comments_header_and_nested_dicts() {
    let d = parse(&format!(
        "{HEADER}a 1; // line comment\n/* block\ncomment */ b  2.5 ;\nsub {{ c word; d {{ e \"str\"; }} }}\n"
    ));
    let keys: Vec<&str> = d.keys().collect();
    assert_eq!(keys, ["FoamFile", "a", "b", "sub"]);
    assert_eq!(d.lookup::<i64>("a").unwrap(), 1);
    assert_eq!(d.lookup::<f64>("b").unwrap(), 2.5);
    let sub = d.sub_dict("sub").unwrap();
    assert_eq!(sub.value("c").unwrap().as_word().unwrap(), "word");
    let e = sub.sub_dict("d").unwrap().value("e").unwrap();
    assert!(matches!(&e.kind, ValueKind::Str(s) if s == "str"));
    assert_eq!(
        d.sub_dict("FoamFile")
            .unwrap()
            .value("class")
            .unwrap()
            .as_word()
            .unwrap(),
        "dictionary"
    );
}

#[test]
fn locations_are_line_and_column() {
    let d = parse("a 1;\n  b   (1 2 3);\nc { d  x; }\n");
    let b = d.value("b").unwrap();
    assert_eq!((b.loc.line, b.loc.col), (2, 7));
    let e = d.get("b").unwrap();
    assert_eq!((e.key_loc.line, e.key_loc.col), (2, 3));
    let x = d.sub_dict("c").unwrap().value("d").unwrap();
    assert_eq!((x.loc.line, x.loc.col), (3, 8));
    assert_eq!(x.loc.path(), Path::new("test/dict"));
}

#[test]
fn multi_token_values_numbers_words() {
    let d = parse("nu nu [0 2 -1 0 0 0 0] 1e-05;\nx -3 +4 .5 5. 1E3 word;\n");
    let v = vals(&d, "nu");
    assert_eq!(v.len(), 3);
    assert!(
        matches!(&v[1].kind, ValueKind::Dimensions(x) if x == &[0.0, 2.0, -1.0, 0.0, 0.0, 0.0, 0.0])
    );
    assert!(matches!(v[2].kind, ValueKind::Float(x) if x == 1e-5));
    let v = vals(&d, "x");
    assert!(matches!(v[0].kind, ValueKind::Int(-3)));
    assert!(matches!(v[1].kind, ValueKind::Int(4)));
    assert!(matches!(v[2].kind, ValueKind::Float(x) if x == 0.5));
    assert!(matches!(v[3].kind, ValueKind::Float(x) if x == 5.0));
    assert!(matches!(v[4].kind, ValueKind::Float(x) if x == 1000.0));
    assert!(matches!(&v[5].kind, ValueKind::Word(w) if w == "word"));
}

#[test]
fn named_dimensions() {
    let d = parse("a [m^2 s^-1];\nb [kg/m^3];\n");
    assert!(
        matches!(&d.value("a").unwrap().kind, ValueKind::Dimensions(x) if x == &[0.0, 2.0, -1.0, 0.0, 0.0, 0.0, 0.0])
    );
    assert!(
        matches!(&d.value("b").unwrap().kind, ValueKind::Dimensions(x) if x == &[1.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
}

#[test]
fn lists_counted_and_uniform() {
    let d = parse("a (1 2 3);\nb 3(1 2.5 3);\nc 4{7};\nd 2{(1 0 0)};\ne ();\nf (a (1 2) b);\ng 2{wall};\nh 2{1.5};\n");
    assert!(matches!(&d.value("a").unwrap().kind, ValueKind::Labels(x) if x == &[1, 2, 3]));
    assert!(matches!(&d.value("b").unwrap().kind, ValueKind::Scalars(x) if x == &[1.0, 2.5, 3.0]));
    assert!(matches!(&d.value("c").unwrap().kind, ValueKind::Labels(x) if x == &[7, 7, 7, 7]));
    assert!(
        matches!(&d.value("d").unwrap().kind, ValueKind::Vectors(x) if x == &[[1.0, 0.0, 0.0]; 2])
    );
    assert!(matches!(&d.value("e").unwrap().kind, ValueKind::List(x) if x.is_empty()));
    let f = d.value("f").unwrap().as_list().unwrap();
    assert_eq!(f.len(), 3);
    assert!(matches!(&f[1].kind, ValueKind::Labels(x) if x == &[1, 2]));
    let g = d.value("g").unwrap().as_list().unwrap();
    assert_eq!(g.len(), 2);
    assert_eq!(g[1].as_word().unwrap(), "wall");
    assert!(matches!(&d.value("h").unwrap().kind, ValueKind::Scalars(x) if x == &[1.5, 1.5]));
}

#[test]
fn compact_vectors_and_label_lists() {
    let d = parse("v ((0 0 0) (1 0.5 0) (1e-3 -2 3));\nf (4(0 1 2 3) 3(4 5 6) (7 8 9 10));\ni ((0 1 2) (3 4 5));\n");
    match &d.value("v").unwrap().kind {
        ValueKind::Vectors(v) => {
            assert_eq!(v, &[[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [1e-3, -2.0, 3.0]])
        }
        k => panic!("{k:?}"),
    }
    match &d.value("f").unwrap().kind {
        ValueKind::LabelLists(l) => {
            assert_eq!(l.len(), 3);
            assert_eq!(l.get(0), &[0, 1, 2, 3]);
            assert_eq!(l.get(1), &[4, 5, 6]);
            assert_eq!(l.get(2), &[7, 8, 9, 10]);
        }
        k => panic!("{k:?}"),
    }
    // Integer triples are label lists, and still readable as vectors.
    let i = d.value("i").unwrap();
    assert!(matches!(&i.kind, ValueKind::LabelLists(_)));
    assert_eq!(
        i.as_vector_list().unwrap(),
        vec![[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]
    );
}

#[test]
fn uniform_and_nonuniform_fields() {
    let d = parse(
        "internalField nonuniform List<scalar> 3(1 2 3);\nU nonuniform List<vector> 2((0 0 0) (1 2 3));\n\
         p uniform 0;\nw uniform (1 0 0);\nl nonuniform List<label> 0();\n",
    );
    let v = vals(&d, "internalField");
    assert_eq!(v.len(), 3);
    assert_eq!(v[0].as_word().unwrap(), "nonuniform");
    assert_eq!(v[1].as_word().unwrap(), "List<scalar>");
    assert!(matches!(&v[2].kind, ValueKind::Scalars(x) if x == &[1.0, 2.0, 3.0]));
    let u = vals(&d, "U");
    assert!(
        matches!(&u[2].kind, ValueKind::Vectors(x) if x == &[[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    );
    assert_eq!(vals(&d, "w")[1].as_vector().unwrap(), [1.0, 0.0, 0.0]);
    assert!(matches!(&vals(&d, "l")[2].kind, ValueKind::Labels(x) if x.is_empty()));
}

#[test]
fn strings_with_escapes_and_pattern_keys() {
    let d = parse(
        "s \"a \\\"q\\\" b\\\\n\";\n\"(inlet|outlet)\" { type patch; }\ndiv(phi,U) Gauss linear;\n\
         \"wall.*\" { type wall; }\n",
    );
    assert!(matches!(&d.value("s").unwrap().kind, ValueKind::Str(s) if s == "a \"q\" b\\\\n"));
    assert!(is_dict(&d, "\"(inlet|outlet)\""));
    assert_eq!(vals(&d, "div(phi,U)").len(), 2);
    let e = d.get_matching("outlet").unwrap();
    assert!(e.is_pattern());
    assert_eq!(e.key_text(), "(inlet|outlet)");
    assert_eq!(d.get_matching("wallLeft").unwrap().key, "\"wall.*\"");
    assert!(d.get_matching("out").is_none());
}

#[test]
fn bare_top_level_list() {
    let d = parse(&format!(
        "{}\n3\n(\n(0 0 0)\n(1 0 0)\n(0 1.5 0)\n)\n",
        HEADER.replace("dictionary", "vectorField")
    ));
    match &d.value("").unwrap().kind {
        ValueKind::Vectors(v) => assert_eq!(v.len(), 3),
        k => panic!("{k:?}"),
    }
    let d = parse(&format!(
        "{}\n2\n(\n4(0 1 2 3)\n3(1 2 3)\n)\n",
        HEADER.replace("dictionary", "faceList")
    ));
    assert!(matches!(&d.value("").unwrap().kind, ValueKind::LabelLists(l) if l.len() == 2));
    let d = parse(&format!(
        "{}\n4\n(\n0 1 1 2\n)\n",
        HEADER.replace("dictionary", "labelList")
    ));
    assert!(matches!(&d.value("").unwrap().kind, ValueKind::Labels(l) if l == &[0, 1, 1, 2]));
    // boundary: a list of dictionaries.
    let d = parse(&format!(
        "{}\n2\n(\n    inlet\n    {{\n        type patch;\n        nFaces 2;\n    }}\n    wall {{ type wall; inGroups 1(wall); }}\n)\n",
        HEADER.replace("dictionary", "polyBoundaryMesh")
    ));
    let l = d.value("").unwrap().as_list().unwrap();
    assert_eq!(l.len(), 4);
    assert_eq!(l[0].as_word().unwrap(), "inlet");
    assert!(matches!(&l[1].kind, ValueKind::Dict(x) if x.lookup::<i64>("nFaces").unwrap() == 2));
}

#[test]
fn variables_scoped_and_dict_copies() {
    let d = parse(
        "a 1;\nv (1 2 3);\ncommon { type fixed; value 2; }\nsub { b $a; c { d $..b; e $:common.value; f $../b; g $a; } }\n\
         inlet { $common; value 3; }\ncopy $common;\nbr ${a};\ng $sub/b;\n",
    );
    let sub = d.sub_dict("sub").unwrap();
    assert_eq!(sub.lookup::<i64>("b").unwrap(), 1);
    let c = sub.sub_dict("c").unwrap();
    assert_eq!(c.lookup::<i64>("d").unwrap(), 1);
    assert_eq!(c.lookup::<i64>("e").unwrap(), 2);
    assert_eq!(c.lookup::<i64>("f").unwrap(), 1);
    assert_eq!(c.lookup::<i64>("g").unwrap(), 1);
    let inlet = d.sub_dict("inlet").unwrap();
    assert_eq!(inlet.keys().collect::<Vec<_>>(), ["type", "value"]);
    assert_eq!(inlet.lookup::<i64>("value").unwrap(), 3);
    assert_eq!(
        d.sub_dict("copy")
            .unwrap()
            .lookup::<String>("type")
            .unwrap(),
        "fixed"
    );
    assert_eq!(d.lookup::<i64>("br").unwrap(), 1);
    assert_eq!(d.lookup::<i64>("g").unwrap(), 1);
}

#[test]
fn variable_matches_pattern_keys() {
    let d = parse("solvers { \"(U|k)\" { tol 1e-6; } UFinal { $U; relTol 0; } }\n");
    let u = d.sub_dict("solvers").unwrap().sub_dict("UFinal").unwrap();
    assert_eq!(u.lookup::<f64>("tol").unwrap(), 1e-6);
}

#[test]
fn duplicate_keys_merge_and_replace() {
    let d = parse("a 1;\nb { x 1; y 2; }\na 2;\nb { y 3; z 4; }\n");
    assert_eq!(d.keys().collect::<Vec<_>>(), ["a", "b"]);
    assert_eq!(d.lookup::<i64>("a").unwrap(), 2);
    let b = d.sub_dict("b").unwrap();
    assert_eq!(b.keys().collect::<Vec<_>>(), ["x", "y", "z"]);
    assert_eq!(b.lookup::<i64>("y").unwrap(), 3);
}

#[test]
fn include_relative_to_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("system/inc")).unwrap();
    std::fs::write(
        dir.path().join("system/inc/common"),
        "FoamFile { version 2.0; }\nx 5;\nsub { y 6; }\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("system/main"),
        "a 1;\n#include \"inc/common\"\nb $x;\n#includeIfPresent \"nothere\"\n",
    )
    .unwrap();
    let d = Dict::read(&dir.path().join("system/main")).unwrap();
    assert_eq!(d.keys().collect::<Vec<_>>(), ["a", "x", "sub", "b"]);
    assert_eq!(d.lookup::<i64>("b").unwrap(), 5);
    let x = d.value("x").unwrap();
    assert!(x.loc.path().ends_with("inc/common"));
    assert_eq!(x.loc.line, 2);
}

/// The error names `test/dict:LINE:COL` and contains every `what`.
fn assert_err(text: &str, line_col: &str, what: &[&str]) {
    let e = parse_err(text);
    assert!(
        e.starts_with(&format!("test/dict:{line_col}:")),
        "location {line_col} expected in:\n{e}"
    );
    for w in what {
        assert!(e.contains(w), "'{w}' expected in:\n{e}");
    }
    // The offending line is shown with a caret.
    assert!(
        e.contains(" | ") && e.contains('^'),
        "no source line in:\n{e}"
    );
}

#[test]
fn error_missing_semicolon() {
    assert_err(
        "a 1;\nsub\n{\n    b 2\n}\n",
        "4:8",
        &["missing ';'", "entry 'b'", "found '}'"],
    );
    assert_err(
        "a 1;\nb 2",
        "2:4",
        &["missing ';'", "entry 'b'", "end of the file"],
    );
}

#[test]
fn error_unclosed_brace_points_at_opening() {
    assert_err(
        "a 1;\nsub\n{\n    b 2;\n",
        "3:1",
        &["keyword 'sub'", "unclosed '{'"],
    );
}

#[test]
fn error_unclosed_paren_points_at_opening() {
    assert_err("a 1;\nv (1 2\n 3\n", "2:3", &["unclosed '('"]);
    assert_err("v ( a b\n", "1:3", &["unclosed '('"]);
    assert_err(
        "v ( a b;\nc 1;\n",
        "1:8",
        &["unexpected ';'", "list opened at line 1, column 3"],
    );
}

#[test]
fn error_unexpected_close_brace() {
    assert_err("a 1;\n}\n", "2:1", &["unexpected '}'"]);
    assert_err("a 1;\nb );\n", "2:3", &["unexpected ')'"]);
}

#[test]
fn error_bad_number() {
    assert_err("a 1.2.3;\n", "1:3", &["bad number '1.2.3'"]);
    assert_err("a (1 2e);\n", "1:6", &["bad number '2e'"]);
}

#[test]
fn error_unterminated_string_and_comment() {
    assert_err("a \"abc;\nb 1;\n", "1:3", &["unterminated string"]);
    assert_err(
        "a 1;\n/* comment\nb 2;\n",
        "2:1",
        &["unterminated comment", "'*/'"],
    );
    assert_err("a #{ code\n", "1:3", &["unterminated verbatim block"]);
}

#[test]
fn error_compiler_directives_refused_with_file_and_line() {
    assert_err(
        "a 1;\nb #calc \"$a*2\";\n",
        "2:3",
        &["#calc needs a C++ compiler", "not supported"],
    );
    assert_err(
        "a 1;\nb #codeStream { code #{ #}; };\n",
        "2:3",
        &["#codeStream needs a C++ compiler"],
    );
    assert_err(
        "a 1;\nb #eval \"1+2\";\n",
        "2:3",
        &["#eval", "not supported"],
    );
    assert_err(
        "a 1;\n#calc \"x\"\n",
        "2:1",
        &["#calc needs a C++ compiler"],
    );
}

#[test]
fn error_unknown_directive_lists_valid_ones() {
    assert_err(
        "a 1;\n#frobnicate x\n",
        "2:1",
        &["unknown directive '#frobnicate'", "#include", "#inputMode"],
    );
    assert_err(
        "#inputMode sometimes\n",
        "1:12",
        &["unknown mode 'sometimes'", "merge, overwrite"],
    );
}

#[test]
fn error_undefined_variable() {
    assert_err(
        "a 1;\nb $nothere;\n",
        "2:3",
        &["undefined variable '$nothere'"],
    );
    assert_err(
        "a 1;\nb c;\nd { $b; }\n",
        "3:5",
        &["must name a sub-dictionary"],
    );
}

#[test]
fn error_counts_checked_in_typed_lists() {
    assert_err(
        "f nonuniform List<scalar> 3(1 2);\n",
        "1:28",
        &["count says 3", "holds 2"],
    );
    // Without a type the count is an ordinary number, as in OpenFOAM's token streams.
    let d = parse("a 3 (1 2);\n");
    assert_eq!(vals(&d, "a").len(), 2);
}

#[test]
fn error_bad_dimensions() {
    assert_err("d [0 1 2];\n", "1:3", &["5 or 7 exponents, found 3"]);
    assert_err(
        "d [m furlong];\n",
        "1:3",
        &["unknown unit 'furlong'", "valid units"],
    );
}

#[test]
fn error_missing_include_names_the_file() {
    let e = parse_err("#include \"nothere\"\n");
    assert!(
        e.starts_with("test/dict:1:10:") && e.contains("cannot open include file test/nothere"),
        "{e}"
    );
}

#[test]
fn input_modes() {
    let d = parse("a 1;\n#inputMode protect\na 2;\n#inputMode overwrite\nb { x 1; }\nb { y 2; }\n");
    assert_eq!(d.lookup::<i64>("a").unwrap(), 1);
    assert_eq!(d.sub_dict("b").unwrap().keys().collect::<Vec<_>>(), ["y"]);
    assert_err(
        "a 1;\n#inputMode error\na 2;\n",
        "3:1",
        &["already defined at test/dict:1:1"],
    );
    let d = parse("#inputMode default\nb { x 1; }\nb { y 2; }\n");
    assert_eq!(
        d.sub_dict("b").unwrap().keys().collect::<Vec<_>>(),
        ["x", "y"]
    );
}

#[test]
fn remove_directive() {
    let d = parse("a 1;\nb 2;\nc 3;\nd1 4;\nd2 5;\n#remove a\n#remove (b \"d.*\")\n");
    assert_eq!(d.keys().collect::<Vec<_>>(), ["c"]);
}

#[test]
fn verbatim_and_line_continued_strings() {
    let d = parse("code #{\n    int x = 1;\n#};\ns \"one\\\ntwo\";\n");
    assert!(
        matches!(&d.value("code").unwrap().kind, ValueKind::Str(s) if s == "\n    int x = 1;\n")
    );
    assert!(matches!(&d.value("s").unwrap().kind, ValueKind::Str(s) if s == "one\ntwo"));
}

#[test]
fn nested_variable_names() {
    let d = parse("model kEqn;\nkEqnCoeffs { ce 1.05; }\nLES { ${:${model}Coeffs} }\n");
    assert_eq!(
        d.sub_dict("LES").unwrap().lookup::<f64>("ce").unwrap(),
        1.05
    );
}

#[test]
fn gz_files_and_fallback() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(
        b"FoamFile { version 2.0; format ascii; class dictionary; object d; }\na (1 2 3);\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("d.gz"), enc.finish().unwrap()).unwrap();
    for p in ["d", "d.gz"] {
        let d = Dict::read(&dir.path().join(p)).unwrap();
        assert!(matches!(&d.value("a").unwrap().kind, ValueKind::Labels(l) if l == &[1, 2, 3]));
        assert!(d.value("a").unwrap().loc.path().ends_with("d.gz"));
    }
    let e = Dict::read(&dir.path().join("nothere"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nothere") && e.contains("not found"), "{e}");
}

#[test]
fn number_before_list_on_one_line_is_not_a_count() {
    // blockMesh's `arc 2 3 (x y z)`: the 3 is a vertex label, also when the point is on the next
    // line; OpenFOAM's long-list layout `N\n(\n...` and `N(...)` are counts.
    let d = parse(
        "edges ( arc 2 3 (0.1 0.4 0) arc 1 2 (1 2) );\ng 2 (a b);\nh 2\n(\na\nb\n);\ni 2(a b);\n\
         j ( arc 0 3\n    (0 1 0) );\n",
    );
    let e = d.value("edges").unwrap().as_list().unwrap();
    assert_eq!(e.len(), 8);
    assert_eq!(e[2].as_i64().unwrap(), 3);
    assert_eq!(e[3].as_vector().unwrap(), [0.1, 0.4, 0.0]);
    assert_eq!(vals(&d, "g").len(), 2);
    assert_eq!(vals(&d, "h").len(), 1);
    assert_eq!(vals(&d, "i").len(), 1);
    assert_eq!(d.value("j").unwrap().as_list().unwrap().len(), 4);
}

#[test]
fn numbers_end_where_openfoam_ends_them() {
    assert_err("nu 1e-XXX;\n", "1:4", &["bad number '1e-'"]);
    let d = parse("a 2D;\n");
    let v = vals(&d, "a");
    assert!(matches!(v[0].kind, ValueKind::Int(2)));
    assert_eq!(v[1].as_word().unwrap(), "D");
}

#[test]
fn include_func_reads_the_etc_function_file() {
    let etc = std::path::Path::new("/usr/share/openfoam/etc/caseDicts/postProcessing/fields/mag");
    if !etc.exists() && std::env::var_os("WM_PROJECT_DIR").is_none() {
        println!("SKIPPED: no OpenFOAM etc directory");
        return;
    }
    let d = parse("functions { #includeFunc mag(U) }\n");
    let f = d.sub_dict("functions").unwrap().sub_dict("mag(U)").unwrap();
    assert_eq!(f.lookup::<String>("type").unwrap(), "mag");
    assert_eq!(f.lookup::<String>("field").unwrap(), "U");
    let e = parse_err("functions { #includeFunc noSuchFunction }\n");
    assert!(
        e.contains("no function object file 'noSuchFunction'"),
        "{e}"
    );
}

#[test]
fn error_implausible_uniform_count() {
    assert_err(
        "a 99999999999{1};\n",
        "1:3",
        &["more than 268435456 elements"],
    );
}

#[test]
fn conditionals() {
    let d = parse(
        "a 1;\nm kEqn;\n#ifeq $m kEqn\n    x 1;\n    #if false\n        y 1;\n    #else\n        y 2;\n    #endif\n\
         #else\n    x 2;\n#endif\n#if $a // comment\nz yes;\n#elif true\nz no;\n#endif\n\
         #ifeq $NO_SUCH_ENV_VAR_XYZ plus\nw 1;\n#elif 0\nw 2;\n#else\nw 3;\n#endif\n\
         sub { #if off\n q \"}\"; #endif\n r 1; }\n",
    );
    assert_eq!(
        d.keys().collect::<Vec<_>>(),
        ["a", "m", "x", "y", "z", "w", "sub"]
    );
    assert_eq!(d.lookup::<i64>("x").unwrap(), 1);
    assert_eq!(d.lookup::<i64>("y").unwrap(), 2);
    assert_eq!(d.lookup::<String>("z").unwrap(), "yes");
    assert_eq!(d.lookup::<i64>("w").unwrap(), 3);
    assert_eq!(d.sub_dict("sub").unwrap().keys().collect::<Vec<_>>(), ["r"]);
    assert_err("#if true\na 1;\n", "1:1", &["no #endif"]);
    assert_err("#if false\na 1;\n", "1:1", &["no matching #endif"]);
    assert_err("a 1;\n#endif\n", "2:1", &["#endif without an #if"]);
    assert_err(
        "#if maybe\n#endif\n",
        "1:5",
        &["#if: expected a switch", "word 'maybe'"],
    );
    assert_err(
        "#if #eval \"1\"\n#endif\n",
        "1:5",
        &["#eval", "not supported"],
    );
}

#[test]
fn named_dictionary_lists() {
    let d = parse("b ( inlet { type patch; } wall { type wall; } );\nc ();\ne ( inlet { } 3 );\n");
    let l = d.value("b").unwrap().as_named_dicts().unwrap();
    assert_eq!(l.len(), 2);
    assert_eq!(l[1].0, "wall");
    assert_eq!(l[1].1.lookup::<String>("type").unwrap(), "wall");
    assert!(d.value("c").unwrap().as_named_dicts().unwrap().is_empty());
    let e = d
        .value("e")
        .unwrap()
        .as_named_dicts()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("test/dict:3:15") && e.contains("expected a name"),
        "{e}"
    );
}
