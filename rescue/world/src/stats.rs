//! Figures over the steps of a run, as every report of timings gives them.

/// The value at quantile `q` (0 to 1) of `sorted`, by nearest rank; `None` when it is empty.
pub fn quantile<T: Copy>(sorted: &[T], q: f64) -> Option<T> {
    let last = sorted.len().checked_sub(1)?;
    sorted.get((last as f64 * q.clamp(0.0, 1.0)).round() as usize).copied()
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    fn nearest_rank() {
        let v = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10];
        assert_eq!(quantile(&v, 0.0), Some(1));
        assert_eq!(quantile(&v, 0.5), Some(6));
        assert_eq!(quantile(&v, 0.99), Some(10));
        assert_eq!(quantile(&v, 1.0), Some(10));
        assert_eq!(quantile::<u64>(&[], 0.5), None);
    }
}
