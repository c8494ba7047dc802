//! Numbers in messages: [`fmt_num`]; names close to a misspelt one: [`close_names`].

/// A number for an error message in short form: plain decimal for `1e-4 ≤ |v| < 1e6` and
/// for 0 (`0.25`, `-1200`), else scientific with the fewest digits that round-trip
/// (`1e308`, `-5e-324`, `1.5e-7`); NaN and ±inf as `NaN`, `inf`, `-inf`.
///
/// Rust's `{}` prints `1e308` as 309 digits; every message that shows a user's number
/// goes through this function instead. Allocates (a `String`): not for real-time code.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || (v.is_finite() && (1e-4..1e6).contains(&v.abs())) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// For "did you mean" in messages (a URDF frame, a block kind): up to five of `names` close
/// to `wanted`: case-insensitive edit distance at most
/// `max(2, len / 3)`, or one name containing the other; closest first.
pub fn close_names<'a>(wanted: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let w = wanted.to_lowercase();
    let limit = (w.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = names
        .filter_map(|n| {
            let l = n.to_lowercase();
            let d = edit_distance(&w, &l);
            let contains = !w.is_empty() && (l.contains(&w) || w.contains(&l));
            (d <= limit || contains).then_some((d, n))
        })
        .collect();
    scored.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(b.1)));
    scored.dedup_by(|a, b| a.1 == b.1);
    scored
        .into_iter()
        .take(5)
        .map(|(_, n)| n.to_string())
        .collect()
}

/// Levenshtein distance over chars (insertions, deletions, substitutions).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = if ca == *cb {
                diag
            } else {
                1 + diag.min(up).min(row[j])
            };
            diag = up;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::{close_names, edit_distance, fmt_num};

    #[test]
    fn edit_distance_matches_hand_computed_values() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("tool0", "tool0"), 0);
        assert_eq!(edit_distance("tool", "tool0"), 1);
    }

    #[test]
    fn close_names_are_sorted_by_distance_and_exclude_far_names() {
        let names = [
            "tool0",
            "wrist_1_link",
            "wrist_2_link",
            "base_link",
            "Tool1",
        ];
        let c = close_names("tool", names.iter().copied());
        assert_eq!(c, ["Tool1", "tool0"]);
        let c = close_names("wrist_3_link", names.iter().copied());
        assert_eq!(c, ["wrist_1_link", "wrist_2_link"]);
        assert!(close_names("gripper", names.iter().copied()).is_empty());
    }

    #[test]
    fn huge_and_tiny_numbers_are_short_and_round_trip() {
        assert_eq!(fmt_num(1e308), "1e308");
        assert_eq!(fmt_num(-1e308), "-1e308");
        assert_eq!(fmt_num(5e-324), "5e-324");
        assert_eq!(fmt_num(1.5e-7), "1.5e-7");
        assert_eq!(fmt_num(f64::MAX), format!("{:e}", f64::MAX));
        for v in [1e308, 5e-324, 1.5e-7, 123456789.125, -3.3e21] {
            assert_eq!(fmt_num(v).parse::<f64>().unwrap(), v);
            assert!(fmt_num(v).len() <= 24, "{}", fmt_num(v));
        }
    }

    #[test]
    fn ordinary_numbers_are_plain() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(-1200.0), "-1200");
        assert_eq!(fmt_num(0.25), "0.25");
        assert_eq!(fmt_num(1e-4), "0.0001");
        assert_eq!(fmt_num(999999.0), "999999");
        assert_eq!(fmt_num(1e6), "1e6");
    }

    #[test]
    fn non_finite_values_are_named() {
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(fmt_num(f64::INFINITY), "inf");
        assert_eq!(fmt_num(f64::NEG_INFINITY), "-inf");
    }
}
