//! The distance from a point to a polyline (the time-free path error's measure), exactly as the
//! brute force over every segment ([`distance_to_polyline`]) gives it, but with most segments
//! skipped: the segments are grouped in blocks of [`BLOCK`], each inside a ball, and a block
//! whose ball is farther than the nearest segment found so far (by more than [`MARGIN`]) cannot
//! hold a nearer one. The search starts at the block of the previous query's nearest segment, so
//! along a run, where consecutive states are near each other, it finds a near segment first.
use nalgebra::SVector;

/// Segments per block.
const BLOCK: usize = 16;
/// How much farther than the nearest segment so far a block's ball must be to be skipped [in
/// the points' unit]: far above the rounding of either distance, so that no segment whose
/// computed distance could be the least is skipped and the result is the brute force's, bit for
/// bit (`tests/closed_loop.rs` checks it on real runs).
const MARGIN: f64 = 1e-9;

/// Distance from `p` to the segment from `a` to `b` (a point when they coincide).
fn segment<const N: usize>(p: &SVector<f64, N>, a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    let d = b - a;
    let len2 = d.norm_squared();
    let s = if len2 > 0.0 { ((p - a).dot(&d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + d * s)).norm()
}

/// Distance from `p` to the polyline through `path` (Euclidean, in the points' own space): every
/// segment tried. The reference [`Polyline::distance`] is held to.
pub fn distance_to_polyline<const N: usize>(p: &SVector<f64, N>, path: &[SVector<f64, N>]) -> f64 {
    if path.len() == 1 {
        return (p - path[0]).norm();
    }
    path.windows(2).map(|w| segment(p, &w[0], &w[1])).fold(f64::INFINITY, f64::min)
}

/// A ball around a block of segments: the segments `first..end` (segment i from point i to
/// point i + 1) lie inside it.
struct Ball<const N: usize> {
    first: usize,
    end: usize,
    centre: SVector<f64, N>,
    radius: f64,
}

/// A polyline made ready for many distance queries.
pub struct Polyline<const N: usize> {
    points: Vec<SVector<f64, N>>,
    balls: Vec<Ball<N>>,
    /// The block of the last query's nearest segment.
    hint: usize,
}

impl<const N: usize> Polyline<N> {
    /// The polyline through `points` (at least one).
    pub fn new(points: Vec<SVector<f64, N>>) -> Polyline<N> {
        let segments = points.len().saturating_sub(1);
        let balls = (0..segments)
            .step_by(BLOCK)
            .map(|first| {
                let end = (first + BLOCK).min(segments);
                let ends = &points[first..=end];
                let (lo, hi) = ends.iter().fold((ends[0], ends[0]), |(lo, hi), q| (lo.inf(q), hi.sup(q)));
                let centre = (lo + hi) / 2.0;
                let radius = ends.iter().map(|q| (q - centre).norm()).fold(0.0, f64::max);
                Ball { first, end, centre, radius }
            })
            .collect();
        Polyline { points, balls, hint: 0 }
    }

    /// The nearest of the segments of `ball` to `p`, or `best` when none is nearer.
    fn nearest_in(&self, p: &SVector<f64, N>, ball: &Ball<N>, best: f64) -> f64 {
        (ball.first..ball.end).map(|i| segment(p, &self.points[i], &self.points[i + 1])).fold(best, f64::min)
    }

    /// Distance from `p` to the polyline: [`distance_to_polyline`]'s value.
    pub fn distance(&mut self, p: &SVector<f64, N>) -> f64 {
        if self.balls.is_empty() {
            return (p - self.points[0]).norm();
        }
        let hint = self.hint.min(self.balls.len() - 1);
        let (mut best, mut nearest_block) = (self.nearest_in(p, &self.balls[hint], f64::INFINITY), hint);
        for (b, ball) in self.balls.iter().enumerate() {
            if b == hint || (p - ball.centre).norm() - ball.radius > best + MARGIN {
                continue;
            }
            let nearest = self.nearest_in(p, ball, best);
            if nearest < best {
                (best, nearest_block) = (nearest, b);
            }
        }
        self.hint = nearest_block;
        best
    }
}
