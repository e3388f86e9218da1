//! Polygon area and centroid, the two derived values RCRS computes for every area
//! (`GeometryTools2D.computeArea` / `computeCentroid`). Both are computed relative to the first
//! vertex: the result is the same up to rounding, but large maps (coordinates of 10⁷ mm) keep
//! their precision.

/// Twice the signed area (shoelace formula) and the centroid sums, relative to `points[0]`.
fn sums(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let Some(&(x0, y0)) = points.first() else { return (0.0, 0.0, 0.0) };
    let (mut twice_area, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (i, &(ax, ay)) in points.iter().enumerate() {
        let (bx, by) = points[(i + 1) % points.len()];
        let (ax, ay, bx, by) = (ax - x0, ay - y0, bx - x0, by - y0);
        let cross = ax * by - bx * ay;
        twice_area += cross;
        cx += (ax + bx) * cross;
        cy += (ay + by) * cross;
    }
    (twice_area, cx, cy)
}

/// The polygon's area, always ≥ 0, in the square of the points' unit.
pub fn area(points: &[(f64, f64)]) -> f64 {
    (sums(points).0 / 2.0).abs()
}

/// The polygon's centroid. A degenerate polygon (area 0) gets the mean of its vertices instead
/// of RCRS's NaN.
pub fn centroid(points: &[(f64, f64)]) -> (f64, f64) {
    let Some(&(x0, y0)) = points.first() else { return (0.0, 0.0) };
    let (twice_area, cx, cy) = sums(points);
    if twice_area == 0.0 || !twice_area.is_finite() {
        let n = points.len() as f64;
        let (sx, sy) = points.iter().fold((0.0, 0.0), |(sx, sy), &(x, y)| (sx + x, sy + y));
        return (sx / n, sy / n);
    }
    (x0 + cx / (3.0 * twice_area), y0 + cy / (3.0 * twice_area))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_both_orientations() {
        let ccw = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)];
        let cw: Vec<_> = ccw.iter().rev().copied().collect();
        assert_eq!(area(&ccw), 8.0);
        assert_eq!(area(&cw), 8.0);
        assert_eq!(centroid(&ccw), (2.0, 1.0));
        assert_eq!(centroid(&cw), (2.0, 1.0));
    }

    #[test]
    fn far_from_origin_and_degenerate() {
        let base = 1.0e7;
        let tri = [(base, base), (base + 3000.0, base), (base, base + 3000.0)];
        assert_eq!(area(&tri), 4.5e6);
        let (x, y) = centroid(&tri);
        assert!((x - (base + 1000.0)).abs() < 1e-6 && (y - (base + 1000.0)).abs() < 1e-6);
        assert_eq!(centroid(&[(0.0, 0.0), (2.0, 0.0), (4.0, 0.0)]), (2.0, 0.0));
        assert_eq!(area(&[]), 0.0);
    }
}
