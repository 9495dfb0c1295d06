//! One module per subcommand, each with a clap `Args` and a `run(args)`.

pub mod align;
pub mod covariance;
pub mod demo;
pub mod evaluate;
pub mod example;
pub mod fit;
pub mod model;
pub mod moments;
pub mod optimize;
pub mod project;
pub mod reconstruct;
pub mod sample;
pub mod study;
