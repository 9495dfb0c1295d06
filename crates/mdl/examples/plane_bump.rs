//! A surface population optimized with formulation II: 6 bi-quadratic plane-bumps
//! of 20 x 20 control points whose bump moves along u, 8 x 8 reparameterizations, 31 x 31
//! mid-point landmarks (as the paper's femur example, Sec. 6.4.2).
//! `cargo run --release -p splinessm-mdl --example plane_bump`

use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_surfaces, CurveOptions, Integration, Memory, Stopping};
use splinessm_paper::PlaneBumpDesign;

fn main() {
    let design = PlaneBumpDesign {
        n_control: 20,
        top_u: 6,
        top_v: 5,
        first_u: 3,
        first_v: 7,
        travel: 6.0,
        ..PlaneBumpDesign::PAPER
    };
    let surfaces = design.build(6).expect("the design fits");
    let options = CurveOptions {
        formulation: Formulation::II,
        integration: Integration::Midpoint(31),
        reparam_degree: 2,
        reparam_coefficients: 8,
        lambda_cut: None,
        stopping: Stopping {
            max_iterations: 300,
            ..Stopping::default()
        },
        memory: Memory::default(),
        search: splinessm_mdl::Search::Local,
    };
    let out = optimize_surfaces(surfaces, &options, &mut |r| {
        if r.iteration % 20 == 0 {
            println!(
                "iteration {:4}  DL {:.6}  |grad| {:.3e}  {:.1} s",
                r.iteration, r.value, r.gradient_norm, r.seconds
            );
        }
    })
    .expect("valid options");
    println!(
        "DL {:.4} -> {:.4} in {} iterations ({}), {:.1} s; eigenvalues {:?} -> {:?}",
        out.initial.description_length,
        out.last.description_length,
        out.history.len() - 1,
        out.termination.describe(),
        out.seconds,
        out.initial.eigenvalues,
        out.last.eigenvalues
    );
}
