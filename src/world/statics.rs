//! The fixed obstacles as the pedestrian model asks about them: a uniform grid of cells over
//! the floor, each listing the obstacles within a walker's reach of it, so that "the nearest
//! obstacle within r" looks at the two or three candidates near a walker and not through
//! rapier's tree of every collider (most of them people, in a crowd).

use rapier3d::parry::query::PointProjection;
use rapier3d::prelude::*;

/// Side of a cell, m.
const CELL: f64 = 1.0;
/// Most cells a side (a larger spread of obstacles gets larger cells).
const MAX_CELLS: usize = 512;

/// Obstacles listed by the cells within `reach` of them.
#[derive(Debug, Clone, Default)]
pub struct ObstacleGrid {
    origin: (f64, f64),
    cell: f64,
    nx: usize,
    ny: usize,
    /// For each cell, the range of its obstacles in `items`.
    starts: Vec<u32>,
    items: Vec<u32>,
    obstacles: Vec<ColliderHandle>,
    /// Each obstacle's box, [`BOX_SLACK`] wider (they never move).
    boxes: Vec<Aabb>,
    reach: f64,
}

/// How much wider than an obstacle's box the grid keeps it, m: a point farther than that from
/// the box is farther from the obstacle than from the box, rounding aside.
const BOX_SLACK: Real = 1e-3;

impl ObstacleGrid {
    /// Indexes `obstacles` (fixed colliders in `physics`) for queries of at most `reach` m.
    pub fn build(physics: &PhysicsWorld, obstacles: &[ColliderHandle], reach: f64) -> ObstacleGrid {
        let aabbs: Vec<Aabb> = obstacles
            .iter()
            .map(|&h| {
                physics.colliders.get(h).map_or(
                    Aabb::new(Vector::splat(Real::MAX), Vector::splat(Real::MAX)),
                    |c| c.compute_aabb().loosened(BOX_SLACK),
                )
            })
            .collect();
        let boxes: Vec<(usize, [f64; 4])> = obstacles
            .iter()
            .enumerate()
            .filter_map(|(i, &h)| {
                let a = physics.colliders.get(h)?.compute_aabb();
                let (lo, hi) = (a.mins, a.maxs);
                Some((
                    i,
                    [
                        lo.x as f64 - reach,
                        lo.y as f64 - reach,
                        hi.x as f64 + reach,
                        hi.y as f64 + reach,
                    ],
                ))
            })
            .collect();
        let mut grid = ObstacleGrid {
            obstacles: obstacles.to_vec(),
            boxes: aabbs,
            reach,
            cell: CELL,
            ..ObstacleGrid::default()
        };
        if boxes.is_empty() {
            return grid;
        }
        let x0 = boxes.iter().map(|b| b.1[0]).fold(f64::INFINITY, f64::min);
        let y0 = boxes.iter().map(|b| b.1[1]).fold(f64::INFINITY, f64::min);
        let x1 = boxes
            .iter()
            .map(|b| b.1[2])
            .fold(f64::NEG_INFINITY, f64::max);
        let y1 = boxes
            .iter()
            .map(|b| b.1[3])
            .fold(f64::NEG_INFINITY, f64::max);
        let span = (x1 - x0).max(y1 - y0);
        grid.cell = CELL.max(span / MAX_CELLS as f64);
        grid.origin = (x0, y0);
        grid.nx = ((x1 - x0) / grid.cell).ceil().max(1.0) as usize;
        grid.ny = ((y1 - y0) / grid.cell).ceil().max(1.0) as usize;
        // Count, then fill (one flat list, cell by cell).
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); grid.nx * grid.ny];
        for (i, b) in &boxes {
            let (cx0, cy0) = grid.cell_of(b[0], b[1]);
            let (cx1, cy1) = grid.cell_of(b[2], b[3]);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    lists[cy * grid.nx + cx].push(*i as u32);
                }
            }
        }
        grid.starts.push(0);
        for l in lists {
            grid.items.extend(l);
            grid.starts.push(grid.items.len() as u32);
        }
        grid
    }

    /// The cell holding (x, y), clamped to the grid.
    fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = ((x - self.origin.0) / self.cell).floor();
        let cy = ((y - self.origin.1) / self.cell).floor();
        (
            cx.clamp(0.0, (self.nx.max(1) - 1) as f64) as usize,
            cy.clamp(0.0, (self.ny.max(1) - 1) as f64) as usize,
        )
    }

    /// The reach the grid was built for, m.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The projection of `at` onto the nearest obstacle within `max` m (at most the grid's
    /// reach), as rapier's query pipeline gives it (solid shapes: a point inside projects
    /// onto itself, `is_inside` set).
    pub fn nearest(
        &self,
        physics: &PhysicsWorld,
        at: Vector,
        max: Real,
    ) -> Option<PointProjection> {
        if self.nx == 0 {
            return None;
        }
        let (x, y) = (at.x as f64, at.y as f64);
        let inside_grid = x >= self.origin.0
            && y >= self.origin.1
            && x < self.origin.0 + self.nx as f64 * self.cell
            && y < self.origin.1 + self.ny as f64 * self.cell;
        if !inside_grid {
            // Farther than the reach from every obstacle.
            return None;
        }
        let (cx, cy) = self.cell_of(x, y);
        let c = cy * self.nx + cx;
        let (from, to) = (self.starts[c] as usize, self.starts[c + 1] as usize);
        let mut best: Option<(Real, PointProjection)> = None;
        for &i in &self.items[from..to] {
            // An obstacle whose (widened) box lies beyond the limit, or beyond the nearest
            // found so far, is no nearer than its box: it cannot be the answer, and its
            // projection is not worked out.
            let b = &self.boxes[i as usize];
            let off = b.distance_to_local_point(at, true);
            if off > max || best.is_some_and(|(d, _)| off > d) {
                continue;
            }
            let Some(col) = physics.colliders.get(self.obstacles[i as usize]) else {
                continue;
            };
            let proj = col.shape().project_point(col.position(), at, true);
            let d = if proj.is_inside {
                0.0
            } else {
                (proj.point - at).length()
            };
            if d <= max && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, proj));
            }
        }
        best.map(|(_, p)| p)
    }
}
