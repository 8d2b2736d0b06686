use rarefoam::foam::Dict;
use std::path::Path;

#[test]
fn scratch_parse_all() {
    let out = std::process::Command::new("sh").arg("-c").arg("find /usr/share/doc/openfoam-examples/examples -path '*/system/*' -type f -o -path '*/constant/*' -type f -o -path '*/0*/*' -type f").output().unwrap();
    let list = String::from_utf8(out.stdout).unwrap();
    let (mut ok, mut bad) = (0, 0);
    for l in list.lines() {
        let p = Path::new(l);
        match Dict::read(p) {
            Ok(_) => ok += 1,
            Err(e) => {
                bad += 1;
                if bad < 60 {
                    println!("{e}\n");
                }
            }
        }
    }
    println!("ok {ok} bad {bad}");
}
