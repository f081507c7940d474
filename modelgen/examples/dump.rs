//! Prints the matrices of a model at the spec's defaults: `cargo run -p modelgen --example dump -- SPEC [SPRINGS]`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let spec = args.get(1).map_or("specs/secaflex.toml", |s| s.as_str());
    let springs = args.get(2).map_or(Ok(2), |s| s.parse())?;
    let arm = modelgen::parse_file(spec)?;
    let model = modelgen::derive(&arm, "dump", modelgen::Technique::Fictitious { springs })?;
    let m = model.evaluate(&model.default_params());
    println!("coordinates: {:?}", model.coordinates);
    println!(
        "M = {:.4}K = {:.2}B = {}C = {}",
        m.mass, m.stiffness, m.input, m.output
    );
    Ok(())
}
