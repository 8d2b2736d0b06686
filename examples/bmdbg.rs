use rarefoam::foam::dict::Dict;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let key = std::env::args().nth(2).unwrap_or("edges".into());
    let d = Dict::read(std::path::Path::new(&p)).unwrap();
    for k in key.split(',') {
        let e = d.values(k).unwrap();
        for v in e {
            println!(
                "{k}: {:?}",
                v.as_list()
                    .map(|l| l.iter().map(|x| x.describe()).collect::<Vec<_>>())
            );
        }
    }
}
