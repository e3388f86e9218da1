//! Packed tables: the answers of a decision over a few small enumerations, held in one 64-bit
//! immediate.

use crate::ir::{eval, ColumnKind, Decision, MISSING};

/// A decision over a few small enumerations as one 64-bit immediate: the answer for every
/// combination of input codes (no value included) is an entry of `width` bits at bit
/// `sum(code << shifts[k]) mod 64`, where no value (255) lands on a position of its own. The
/// per-instance entry point then reads the codes, adds, shifts and masks: no branches, no
/// loads besides the codes, fewer instructions than selecting over the tests. Assumes codes
/// below the range's size or [`MISSING`], as every column holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct PackedTable {
    pub bits: u64,
    pub width: u32,
    /// Per input, the shift of its code.
    pub shifts: Vec<u32>,
    /// Entries hold the code plus one (wrapping), for answers that include no value.
    pub plus_one: bool,
}

impl PackedTable {
    pub fn of(d: &Decision) -> Option<PackedTable> {
        let sizes: Vec<usize> = d
            .inputs
            .iter()
            .map(|i| match &i.kind {
                ColumnKind::Code(values) if values.len() < 64 => Some(values.len()),
                _ => None,
            })
            .collect::<Option<_>>()?;
        // Every code and no value, per input.
        let combos = sizes.iter().try_fold(1usize, |n, &s| n.checked_mul(s + 1).filter(|&n| n <= 64))?;
        // Beyond four inputs the search for shifts below grows (6^n) for tables that rarely fit.
        if sizes.is_empty() || sizes.len() > 4 {
            return None;
        }
        let mut answers = Vec::with_capacity(combos);
        let mut codes = vec![0u8; sizes.len()];
        for mut c in 0..combos {
            for (k, &s) in sizes.iter().enumerate() {
                let i = c % (s + 1);
                c /= s + 1;
                codes[k] = if i == s { MISSING } else { i as u8 };
            }
            answers.push((codes.clone(), eval::chain(&d.chain, &codes, d.default)?));
        }
        let plus_one = answers.iter().any(|(_, a)| *a == MISSING);
        let entry = |a: u8| u64::from(if plus_one { a.wrapping_add(1) } else { a });
        let largest = answers.iter().map(|(_, a)| entry(*a)).max().unwrap_or(0);
        let width = (64 - largest.leading_zeros()).max(1);
        if combos * width as usize > 64 {
            return None;
        }
        // The cheapest shifts that give every combination a window of its own: fewest
        // shift instructions, then the smallest shifts.
        let n = sizes.len();
        let mut best: Option<(u32, Vec<u32>)> = None;
        let mut shifts = vec![0u32; n];
        'all: for mut s in 0..6usize.pow(n as u32) {
            for sh in shifts.iter_mut() {
                *sh = (s % 6) as u32;
                s /= 6;
            }
            let mut used = 0u64;
            for (codes, _) in &answers {
                let at = PackedTable::position(codes, &shifts);
                if at + u64::from(width) > 64 {
                    continue 'all;
                }
                let window = ((1u64 << width) - 1) << at;
                if used & window != 0 {
                    continue 'all;
                }
                used |= window;
            }
            let low = *shifts.iter().min().unwrap_or(&0);
            let cost = shifts.iter().filter(|&&sh| sh > low + 3).count() as u32 + u32::from(low > 0);
            let cost = cost * 64 + shifts.iter().sum::<u32>();
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, shifts.clone()));
            }
        }
        let (_, shifts) = best?;
        let bits = answers.iter().fold(0u64, |t, (codes, a)| t | entry(*a) << PackedTable::position(codes, &shifts));
        Some(PackedTable { bits, width, shifts, plus_one })
    }

    /// The bit at which a combination's entry starts, as the compiled code computes it: the
    /// sum wraps, and a shift takes its amount modulo 64.
    fn position(codes: &[u8], shifts: &[u32]) -> u64 {
        codes.iter().zip(shifts).fold(0u64, |at, (&c, &sh)| at.wrapping_add(u64::from(c) << sh)) % 64
    }
}
