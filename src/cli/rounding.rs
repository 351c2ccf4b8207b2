//! Rounding of the numbers the JSON outputs print (docs/json-outputs.md says to how many
//! decimals each field is rounded).

/// `v` rounded to `digits` decimals.
pub fn round(v: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (v * s).round() / s
}

/// Every element of `v` rounded to `digits` decimals.
pub fn round_all<const N: usize>(v: [f64; N], digits: i32) -> [f64; N] {
    v.map(|x| round(x, digits))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_half_away_from_zero_to_the_given_decimals() {
        assert_eq!(round(1.23456, 3), 1.235);
        assert_eq!(round(-0.00005, 4), -0.0001);
        assert_eq!(round_all([0.12345, 2.0], 2), [0.12, 2.0]);
    }
}
