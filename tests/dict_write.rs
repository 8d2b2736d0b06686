//! The writer: OpenFOAM's layout, and parse(write(d)) == d.

#[path = "common/parser.rs"]
mod parser_common;

use parser_common::{canon_dict, cmp_dicts, parse};
use rarefoam::foam::dict_write::{
    quote, write_entries, write_entries_with, write_values, WriteOptions,
};

#[test]
fn layout_keyword_padding_subdicts_and_blank_lines() {
    let d = parse("a 1;\nveryLongKeywordName 2.5;\nsub { b (1 2 3); c { d \"s\"; } e; }\nf [0 2 -1 0 0 0 0] 1e-05;\n");
    let want = "\
a               1;

veryLongKeywordName 2.5;

sub
{
    b               ( 1 2 3 );
    c
    {
        d               \"s\";
    }
    e               ;
}

f               [ 0 2 -1 0 0 0 0 ] 1e-05;
";
    assert_eq!(write_entries(&d, 0), want);
}

#[test]
fn compound_lists_as_openfoam_writes_them() {
    let d = parse(
        "a nonuniform List<scalar> 3(1 2.5 3);\nb List<scalar> 4{2};\nc List<vector> 2((1 2 3) (4 5 6));\n\
         l nonuniform List<scalar> 12(1 2 3 4 5 6 7 8 9 10 11 12);\n",
    );
    assert_eq!(
        write_values(d.values("a").unwrap()),
        "nonuniform List<scalar> 3(1 2.5 3)"
    );
    assert_eq!(write_values(d.values("b").unwrap()), "List<scalar> 4{2}");
    assert_eq!(
        write_values(d.values("c").unwrap()),
        "List<vector> 2((1 2 3) (4 5 6))"
    );
    assert_eq!(
        write_values(d.values("l").unwrap()),
        "nonuniform List<scalar> \n12\n(\n1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n11\n12\n)\n"
    );
}

#[test]
fn lists_of_dicts_inline_and_vectors() {
    let d = parse("b ( inlet { type patch; n 2; } );\nv ((0 0.5 1e-7) (1 2 3.25));\nf (4(0 1 2 3) (4 5 6));\n");
    assert_eq!(
        write_values(d.values("b").unwrap()),
        "( inlet { type patch ; n 2 ; } )"
    );
    assert_eq!(
        write_values(d.values("v").unwrap()),
        "( ( 0 0.5 1e-07 ) ( 1 2 3.25 ) )"
    );
    assert_eq!(
        write_values(d.values("f").unwrap()),
        "( ( 0 1 2 3 ) ( 4 5 6 ) )"
    );
}

#[test]
fn precision_is_configurable() {
    let d = parse("pi 3.14159265358979;\n");
    assert_eq!(write_entries(&d, 0), "pi              3.14159;\n");
    let o = WriteOptions { precision: 12 };
    assert_eq!(
        write_entries_with(&d, 0, &o),
        "pi              3.14159265359;\n"
    );
}

#[test]
fn quoting_escapes_like_openfoam() {
    assert_eq!(quote("a \"b\" c"), "\"a \\\"b\\\" c\"");
    assert_eq!(quote("back\\slash"), "\"back\\slash\"");
    assert_eq!(quote("two\nlines"), "\"two\\\nlines\"");
}

#[test]
fn round_trip() {
    let text = "FoamFile { version 2.0; format ascii; class dictionary; object x; }\n\
        a 1; b 2.5e-10; c word; d \"str \\\"q\\\"\"; e (1 2 3); f ((0 0 0) (1 2 3.5)); g (4(0 1 2 3) 3(1 2 3));\n\
        h { i uniform (0 0 0); j nonuniform List<scalar> 2(1 2); \"(p|U)\" { k [0 1 -1 0 0 0 0] 2; } }\n\
        l ( a { b 1; } c { d (1 2); } ); m (); n 3{1.5}; o #{ code #};\n";
    let d = parse(text);
    let again = parse(&write_entries(&d, 0));
    cmp_dicts(&canon_dict(&d), &canon_dict(&again), "").unwrap();
}

#[test]
fn bare_polymesh_lists_in_file_layout() {
    use rarefoam::foam::dict_write::write_entry;
    let b = parse("FoamFile { version 2.0; format ascii; class polyBoundaryMesh; object boundary; }\n\
        2\n(\n    inlet\n    {\n        type patch;\n        nFaces 2;\n        inGroups 1(wall);\n    }\n    out { type wall; }\n)\n");
    assert_eq!(
        write_entry(b.get("").unwrap(), 0),
        "2\n(\n    inlet\n    {\n        type            patch;\n        nFaces          2;\n        \
         inGroups        ( wall );\n    }\n    out\n    {\n        type            wall;\n    }\n)\n"
    );
    let f = parse("FoamFile { version 2.0; format ascii; class faceList; object faces; }\n2\n(\n4(0 1 2 3)\n3(4 5 6)\n)\n");
    assert_eq!(
        write_entry(f.get("").unwrap(), 0),
        "2\n(\n4(0 1 2 3)\n3(4 5 6)\n)\n"
    );
    let p = parse("FoamFile { version 2.0; format ascii; class vectorField; object points; }\n2\n(\n(0 0 0)\n(1 0.5 2e-07)\n)\n");
    assert_eq!(
        write_entry(p.get("").unwrap(), 0),
        "2\n(\n(0 0 0)\n(1 0.5 2e-07)\n)\n"
    );
    // And it reads back.
    let again = parse(&write_entries(&p, 0));
    cmp_dicts(&canon_dict(&p), &canon_dict(&again), "").unwrap();
}
