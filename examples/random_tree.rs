//! Writes a random spatial tree as a URDF: `cargo run --release --example random_tree -- <joints>
//! <out.urdf> [seed]`. Revolute joints about random unit axes, origins at random offsets and
//! orientations, links with random full inertias (positive definite, every product nonzero) and mass
//! centres off the joint axes; each link hangs from a random earlier one (a third of the time from
//! the one just before it, so there are long branches as well as short ones). The same file is read
//! by `examples/robot.rs` and by Pinocchio (`compare/pin_robot.sh`), so both time the same tree.

use std::fmt::Write;

struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(n), Some(out)) = (args.first().and_then(|a| a.parse::<usize>().ok()), args.get(1)) else {
        eprintln!("usage: random_tree <joints> <out.urdf> [seed]");
        std::process::exit(2);
    };
    let seed = args.get(2).and_then(|s| s.parse::<u64>().ok()).unwrap_or(0x5eed_1234_abcd_0001);
    let mut rng = Rng(seed | 1);
    let mut s = String::new();
    writeln!(
        s,
        "<?xml version=\"1.0\"?>\n<!-- A random spatial tree of {n} revolute joints (symdyn examples/random_tree.rs, seed {seed}). -->"
    )?;
    writeln!(s, "<robot name=\"tree{n}\">")?;
    let inertial = |rng: &mut Rng, s: &mut String| -> std::fmt::Result {
        // A = random 3x3; I = A Aᵀ + 0.01 (positive definite, full).
        let a: Vec<f64> = (0..9).map(|_| rng.range(-0.2, 0.2)).collect();
        let m = |i: usize, j: usize| {
            (0..3).map(|k| a[3 * i + k] * a[3 * j + k]).sum::<f64>() + if i == j { 0.01 } else { 0.0 }
        };
        writeln!(
            s,
            "    <inertial><origin xyz=\"{:.4} {:.4} {:.4}\" rpy=\"{:.4} {:.4} {:.4}\"/><mass value=\"{:.4}\"/>\n      <inertia ixx=\"{:.6}\" iyy=\"{:.6}\" izz=\"{:.6}\" ixy=\"{:.6}\" ixz=\"{:.6}\" iyz=\"{:.6}\"/></inertial>",
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
            rng.range(0.5, 3.0),
            m(0, 0),
            m(1, 1),
            m(2, 2),
            m(0, 1),
            m(0, 2),
            m(1, 2)
        )
    };
    writeln!(s, "  <link name=\"base\"/>")?;
    for k in 1..=n {
        writeln!(s, "  <link name=\"link{k}\">")?;
        inertial(&mut rng, &mut s)?;
        writeln!(s, "  </link>")?;
    }
    for k in 1..=n {
        let parent = if k == 1 || rng.unit() < 1.0 / 3.0 { k - 1 } else { (rng.unit() * k as f64) as usize };
        let parent = if parent == 0 { "base".to_string() } else { format!("link{parent}") };
        let axis: Vec<f64> = (0..3).map(|_| rng.range(-1.0, 1.0)).collect();
        let norm = axis.iter().map(|c| c * c).sum::<f64>().sqrt();
        writeln!(
            s,
            "  <joint name=\"j{k}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"link{k}\"/>\n    <origin xyz=\"{:.4} {:.4} {:.4}\" rpy=\"{:.4} {:.4} {:.4}\"/><axis xyz=\"{:.6} {:.6} {:.6}\"/>\n    <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"10\"/></joint>",
            rng.range(-0.3, 0.3),
            rng.range(-0.3, 0.3),
            rng.range(-0.3, 0.3),
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
            axis[0] / norm,
            axis[1] / norm,
            axis[2] / norm
        )?;
    }
    writeln!(s, "</robot>")?;
    std::fs::write(out, s)?;
    Ok(())
}
