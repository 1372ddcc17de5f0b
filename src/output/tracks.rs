//! Paths kept for pictures of a run (the overview frames, the trajectory plot), with memory
//! bounded however long the run.

/// A body's path: a point is added when the body has moved `spacing` (1 cm at first); past
/// [`MAX_TRACK_POINTS`] every other point is dropped and the spacing doubled.
#[derive(Debug, Clone)]
pub struct Track {
    points: Vec<(f32, f32)>,
    spacing: f32,
}

/// Most points a track holds before it is thinned.
pub const MAX_TRACK_POINTS: usize = 16_384;

impl Default for Track {
    fn default() -> Self {
        Self::new()
    }
}

impl Track {
    /// An empty track.
    pub fn new() -> Self {
        Self {
            points: Vec::new(),
            spacing: 0.01,
        }
    }

    /// The points kept, in time order (world frame, m).
    pub fn points(&self) -> &[(f32, f32)] {
        &self.points
    }

    /// The points kept, widened to f64.
    pub fn points_f64(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|&(x, y)| (x as f64, y as f64))
            .collect()
    }

    /// Adds the body's position, if it has moved far enough since the last point kept.
    pub fn push(&mut self, p: (f64, f64)) {
        let p = (p.0 as f32, p.1 as f32);
        let far = self
            .points
            .last()
            .is_none_or(|l| (l.0 - p.0).hypot(l.1 - p.1) >= self.spacing);
        if !far {
            return;
        }
        if self.points.len() >= MAX_TRACK_POINTS {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.spacing *= 2.0;
        }
        self.points.push(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thins_past_the_bound_and_keeps_the_ends() {
        let mut t = Track::new();
        for i in 0..(3 * MAX_TRACK_POINTS) {
            t.push((i as f64 * 0.02, 0.0));
        }
        assert!(t.points().len() <= MAX_TRACK_POINTS + 1);
        assert_eq!(t.points()[0], (0.0, 0.0));
        let last = t.points().last().copied().unwrap_or_default();
        assert!(last.0 > 0.9 * (3 * MAX_TRACK_POINTS) as f32 * 0.02, "{last:?}");
        // a body standing still adds nothing
        let n = t.points().len();
        t.push((last.0 as f64, 0.0));
        assert_eq!(t.points().len(), n);
    }
}
