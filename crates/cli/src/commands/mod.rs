//! One module per subcommand, each with a clap `Args` and a `run(args)`.

pub mod covariance;
pub mod model;
pub mod sample;
