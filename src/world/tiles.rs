//! Large obstacles as compounds of small pieces (issue 14).
//!
//! parry's shape casts (the people's sweeps) and contact queries run in f32 and lose the contact
//! with a long box or wall: measured with the person walking into a box face (1 m box: stops
//! at the face; 10 m: 2 cm deep; 100 m: 4 cm; 1 km: 11 cm; 10 km: 0.7 m), a wall of 5 km or
//! longer lets the person walk straight through, and a wall of 1e20 m panics inside parry's
//! EPA. The error grows with the size of the shape, not with its distance from the origin, so
//! a cuboid whose side is over [`PIECE`] is built as a compound of cuboids of at most
//! [`PIECE`] a side: each query then runs in a piece's own frame, where the numbers are small.
//! Only the pieces round the edge are kept (the robot and the person start outside every
//! obstacle and cannot get in), so a 10 km box is 1996 pieces, not 250000.

use rapier3d::prelude::*;

pub use crate::scene::bounds::{PIECE, piece_count as count, pieces_of as pieces};

/// A cuboid of sides `sx`, `sy`, `sz` (metres) centred on its local origin: one shape when
/// both planar sides are at most [`PIECE`] (what every shipped scene has), else the ring of
/// pieces round its edge as one compound collider.
pub fn cuboid(sx: f64, sy: f64, sz: f64) -> ColliderBuilder {
    let (nx, ny) = (count(sx), count(sy));
    let hz = (sz / 2.0) as Real;
    if nx == 1 && ny == 1 {
        return ColliderBuilder::cuboid((sx / 2.0) as Real, (sy / 2.0) as Real, hz);
    }
    let (tx, ty) = (sx / nx as f64, sy / ny as f64);
    let piece = SharedShape::cuboid((tx / 2.0) as Real, (ty / 2.0) as Real, hz);
    let mut shapes = Vec::with_capacity(pieces(sx, sy));
    for i in 0..nx {
        for j in 0..ny {
            if i != 0 && i != nx - 1 && j != 0 && j != ny - 1 {
                continue; // inside the ring: nothing can reach it
            }
            let x = -sx / 2.0 + (i as f64 + 0.5) * tx;
            let y = -sy / 2.0 + (j as f64 + 0.5) * ty;
            shapes.push((
                Pose::from_translation(Vector::new(x as Real, y as Real, 0.0)),
                piece.clone(),
            ));
        }
    }
    ColliderBuilder::compound(shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_boxes_stay_one_shape_and_large_ones_are_rings() {
        assert_eq!(pieces(0.6, 0.6), 1);
        assert_eq!(pieces(20.0, 0.1), 1);
        assert_eq!(pieces(20.5, 0.1), 2);
        assert_eq!(pieces(10_000.0, 0.1), 500);
        assert_eq!(pieces(10_000.0, 10_000.0), 1996);
        let c = cuboid(60.0, 60.0, 1.0).build();
        let shape = c.shape().as_compound().expect("a compound");
        assert_eq!(shape.shapes().len(), 8);
        // The compound covers the same box as the one shape would.
        let aabb = c.shape().compute_local_aabb();
        assert!((aabb.maxs.x - 30.0).abs() < 1e-4 && (aabb.mins.y + 30.0).abs() < 1e-4);
        assert!(cuboid(1.0, 2.0, 3.0).build().shape().as_cuboid().is_some());
    }
}
