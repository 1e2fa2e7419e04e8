//! Writes a model's state derivative, mass matrix and forcing as C99 (a header and a source that need
//! only `<math.h>`), for a controller or any C toolchain:
//! `cargo run --release --example emit_c -- cart_pole out/` writes `out/cart_pole.h` and
//! `out/cart_pole.c`; `-- n_pendulum_cart_10 out/` the ten-link chain's, `-- bicycle out/` the Whipple
//! bicycle's (constrained: the dependent speeds eliminated inside). Then, for example,
//! `cc -std=c99 -O2 -c out/cart_pole.c`.

use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::StateDerivative;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = args.first().map(String::as_str).unwrap_or("cart_pole");
    let dir = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("."));
    let eom = match model {
        "cart_pole" => kane(&models::cart_pole().model)?,
        "bicycle" => kane(&models::bicycle().model)?,
        other => match other.strip_prefix("n_pendulum_cart_").map(str::parse::<usize>) {
            Some(Ok(n)) if n >= 1 => kane(&models::n_pendulum_cart(n).model)?,
            _ => {
                return Err(format!("unknown model `{other}`: cart_pole, bicycle or n_pendulum_cart_N (N >= 1)").into());
            }
        },
    };
    let c = StateDerivative::new(&eom)?.emit_c(model)?;
    std::fs::create_dir_all(&dir)?;
    for (ext, text) in [("h", &c.header), ("c", &c.source)] {
        let path = dir.join(format!("{model}.{ext}"));
        std::fs::write(&path, text)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
