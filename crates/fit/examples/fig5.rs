//! Prints the tables of docs/fitting.md for the paper's Fig. 5: `|C|` of the quarter
//! circles fitted with quadratic B-splines of 4 to 20 control points, for each data
//! parameterization and sampling scheme.
//!
//! ```text
//! cargo run --release -p splinessm-fit --example fig5
//! ```

#[path = "../tests/fig5_study/mod.rs"]
mod study;

use splinessm_fit::Parameterization;
use splinessm_paper::SamplingScheme;

fn main() {
    for parameterization in Parameterization::ALL {
        println!("### Parameterization `{}`\n", parameterization.name());
        print!("| control points |");
        for f in ["I", "II"] {
            for s in SamplingScheme::PAPER {
                print!(" F{f} {} |", s.name());
            }
        }
        println!(" max RMS |");
        println!("|---:|{}---:|", "---:|".repeat(6));
        for n in study::CONTROL_POINTS {
            let norms: Vec<study::Norms> = SamplingScheme::PAPER
                .iter()
                .map(|&s| study::norms(s, parameterization, n))
                .collect();
            print!("| {n} |");
            for x in &norms {
                print!(" {:.5} |", x.fi);
            }
            for x in &norms {
                print!(" {:.5} |", x.fii);
            }
            let rms = norms.iter().map(|x| x.rms).fold(0.0, f64::max);
            println!(" {rms:.1e} |");
        }
        println!();
    }
}
