//! Writes a model's compiled state derivative as Rust source, PyDy-style generated code that depends on
//! nothing: `cargo run --release --example emit_rust -- n_pendulum_cart 3 > rhs.rs` prints one (also
//! `cart_pole` and `bicycle`, a constrained system: the dependent speeds are eliminated inside);
//! `cargo run --release --example emit_rust -- --all examples/generated` rewrites the files that
//! `tests/numeric_emitted.rs` and the `rhs_speed` example compile.

use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::StateDerivative;

/// The files the repository keeps, by name.
const GENERATED: [&str; 7] = [
    "cart_pole",
    "n_pendulum_cart_1",
    "n_pendulum_cart_3",
    "n_pendulum_cart_5",
    "n_pendulum_cart_10",
    "n_pendulum_cart_20",
    "bicycle",
];

/// The models whose batched code (`StateDerivative::emit_rust_batch`) the repository keeps too, as
/// `<name>_batch.rs`.
const BATCHED: [&str; 2] = ["n_pendulum_cart_10", "bicycle"];

fn source(model: &str, links: usize) -> Result<String, symdyn::Error> {
    rhs(model, links)?.emit_rust("rhs")
}

fn rhs(model: &str, links: usize) -> Result<StateDerivative, symdyn::Error> {
    let eom = match model {
        "cart_pole" => kane(&models::cart_pole().model)?,
        "bicycle" => kane(&models::bicycle().model)?,
        _ => kane(&models::n_pendulum_cart(links.max(1)).model)?,
    };
    StateDerivative::new(&eom)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("--all") => {
            let dir = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("examples/generated"));
            std::fs::create_dir_all(&dir)?;
            for name in GENERATED {
                let src = match name.strip_prefix("n_pendulum_cart_") {
                    Some(n) => source("n_pendulum_cart", n.parse()?)?,
                    None => source(name, 0)?,
                };
                std::fs::write(dir.join(format!("{name}.rs")), src)?;
                println!("wrote {}", dir.join(format!("{name}.rs")).display());
            }
            for name in BATCHED {
                let rhs = match name.strip_prefix("n_pendulum_cart_") {
                    Some(n) => rhs("n_pendulum_cart", n.parse()?)?,
                    None => rhs(name, 0)?,
                };
                let path = dir.join(format!("{name}_batch.rs"));
                std::fs::write(&path, rhs.emit_rust_batch("rhs_batch")?)?;
                println!("wrote {}", path.display());
            }
        }
        Some("n_pendulum_cart") => {
            let n: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(1);
            print!("{}", source("n_pendulum_cart", n)?);
        }
        Some("cart_pole") | None => print!("{}", source("cart_pole", 0)?),
        Some("bicycle") => print!("{}", source("bicycle", 0)?),
        Some(other) => return Err(format!("unknown model `{other}`: cart_pole, bicycle or n_pendulum_cart N").into()),
    }
    Ok(())
}
