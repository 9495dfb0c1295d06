//! The size limits of the whole library, in one place: every layer checks a plan against
//! these before it allocates, so that a huge request fails with a message naming the figure
//! rather than exhausting memory.

/// The most coordinates (shapes x points x dimension) that any sampling builds at once:
/// 1e8 numbers, 0.8 GB.
pub const MAX_COORDINATES: usize = 100_000_000;

/// The most shapes of a computation that forms and decomposes an `nS x nS` matrix (the
/// optimizer's Gram, the quality measures): 20 000 shapes make a 3.2 GB matrix and about
/// 1e13 operations.
pub const MAX_SHAPES: usize = 20_000;

/// The most numbers of any one dense matrix or band a computation holds: 4e8 float64,
/// 3.2 GB, the `nS x nS` matrix of [`MAX_SHAPES`] shapes.
pub const MAX_MATRIX_NUMBERS: usize = 400_000_000;

/// The most bytes a command writes into one output file (a table, a plot, a population):
/// 1 GB.
pub const MAX_OUTPUT_BYTES: u64 = 1 << 30;

/// The most free variables of an optimization in all.
pub const MAX_VARIABLES: usize = 10_000_000;

/// The most random numbers a sampler draws at once.
pub const MAX_DRAWS: usize = 100_000_000;

pub use crate::quadrature::MAX_GAUSS_POINTS;

/// Whether `n` samples per shape (an `n x n` grid when `grid`, as for surfaces) of `shapes`
/// shapes in `dim` dimensions stay within [`MAX_COORDINATES`] (false when the count
/// overflows).
///
/// ```
/// use splinessm_geometry::limits::samples_fit;
/// assert!(samples_fit(1000, false, 100, 2));
/// assert!(!samples_fit(10_000, true, 4, 3)); // 1.2e9 coordinates
/// assert!(!samples_fit(usize::MAX, false, 2, 2));
/// ```
pub fn samples_fit(n: usize, grid: bool, shapes: usize, dim: usize) -> bool {
    let per_shape = if grid { n.checked_mul(n) } else { Some(n) };
    per_shape
        .and_then(|p| p.checked_mul(shapes))
        .and_then(|p| p.checked_mul(dim))
        .is_some_and(|total| total <= MAX_COORDINATES)
}
