//! What real golf looks like: the ranges of swings and clubs, and the warnings an answer
//! carries for inputs far outside them.
//!
//! The model has no speed limit and takes any positive length: a swing at 10⁶ mph has an
//! impact state (`Kα` ≈ −4·10⁹ N m), which the service answers, since refusing it would be a
//! rule the model does not have. But a person who typed an extra zero deserves to be told, so
//! each answer lists, under `warnings`, the inputs far outside what golfers and clubs do. The
//! ranges are generous on purpose: a warning means "no golfer does this", not "unusual". The
//! schema's descriptions state the same ranges (a test holds the two together).

use serde::Serialize;
use utoipa::ToSchema;

use crate::error::readable;

/// An input far outside real golf. The answer is computed all the same: the model has no
/// limit there, but its numbers describe no golfer's swing.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
#[schema(example = json!({
    "field": "swing.club_speed_mph",
    "message": "club_speed_mph = 1000000: far outside golf, where club-head speeds at impact are \
        about 20–70 m/s (45–157 mph); the answer is the model's, but no golfer swings so"
}))]
pub struct Warning {
    /// Path of the input in the request, as for errors: `swing.club_speed_mph`,
    /// `swings[3].xi`, `model.club_length_m`; a bare name for a query parameter.
    pub field: String,
    /// What is far outside golf, and what golf's range is, in words.
    pub message: String,
}

/// The range of one quantity in real golf, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GolfRange {
    /// The least value golf has, SI.
    pub(crate) min: f64,
    /// The largest value golf has, SI.
    pub(crate) max: f64,
    /// What the quantity is, as a sentence's subject ("club-head speeds at impact").
    pub(crate) what: &'static str,
    /// The range in words, as the schema's descriptions state it ("about 20–70 m/s (45–157
    /// mph)").
    pub(crate) span: &'static str,
}

/// Club-head speed at impact: from a short iron of a slow swinger (about 45 mph) to the
/// long-drive champions (about 150 mph).
pub(crate) const CLUB_SPEED: GolfRange = GolfRange {
    min: 20.0,
    max: 70.0,
    what: "club-head speeds at impact are",
    span: "about 20–70 m/s (45–157 mph)",
};

/// `δ`, how far inside full extension the line lies: the paper takes 7.84 cm and fits 2–5 in.
pub(crate) const DELTA: GolfRange = GolfRange {
    min: 0.01,
    max: 0.2,
    what: "δ is",
    span: "about 0.01–0.2 m (0.4–8 in)",
};

/// `ξ`, the path's curvature: the paper's figures and fit span 0.6–1.4.
pub(crate) const XI: GolfRange = GolfRange {
    min: 0.5,
    max: 2.0,
    what: "ξ is",
    span: "about 0.5–2",
};

/// `R2`, hands to face: from a short putter to the 48 in limit of the rules.
pub(crate) const CLUB_LENGTH: GolfRange = GolfRange {
    min: 0.7,
    max: 1.3,
    what: "clubs measure, from the hands to the face,",
    span: "about 0.7–1.3 m",
};

/// `M2`: from a light driver to a heavy putter.
pub(crate) const CLUB_MASS: GolfRange = GolfRange {
    min: 0.2,
    max: 0.7,
    what: "clubs weigh",
    span: "about 0.2–0.7 kg",
};

/// `⟨R2⟩`, hands to the club's centre of mass: about 0.6 of the club's length.
pub(crate) const CLUB_CM_DISTANCE: GolfRange = GolfRange {
    min: 0.3,
    max: 1.0,
    what: "a club's centre of mass is, from the hands,",
    span: "about 0.3–1.0 m",
};

/// `R1`, mid-sternum to the hands.
pub(crate) const ARM_LENGTH: GolfRange = GolfRange {
    min: 0.5,
    max: 1.0,
    what: "the hands are, from the mid-sternum,",
    span: "about 0.5–1.0 m",
};

impl GolfRange {
    /// A warning about the input at `field` (its path), sent as `name` = `sent` and `si` in
    /// SI, when `si` is outside the range.
    pub(crate) fn check(
        &self,
        field: String,
        name: &str,
        sent: f64,
        si: f64,
        warnings: &mut Vec<Warning>,
    ) {
        if (self.min..=self.max).contains(&si) {
            return;
        }
        warnings.push(Warning {
            field,
            message: format!(
                "{name} = {}: far outside golf, where {} {}; the answer is the model's, but no \
                 golfer swings so",
                readable(sent),
                self.what,
                self.span
            ),
        });
    }
}

/// `prefix.name`, or `name` alone for a query parameter (`prefix` empty).
pub(crate) fn path(prefix: &str, name: &str) -> String {
    match prefix {
        "" => name.to_string(),
        prefix => format!("{prefix}.{name}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_inside_the_range_warn_of_nothing_and_outside_name_the_field_as_sent() {
        let mut warnings = Vec::new();
        CLUB_SPEED.check(
            "swing.club_speed_mph".into(),
            "club_speed_mph",
            100.0,
            44.704,
            &mut warnings,
        );
        assert!(warnings.is_empty());
        CLUB_SPEED.check(
            "swing.club_speed_mph".into(),
            "club_speed_mph",
            1e6,
            447_040.0,
            &mut warnings,
        );
        assert_eq!(warnings.len(), 1);
        assert_eq!(warnings[0].field, "swing.club_speed_mph");
        assert!(warnings[0]
            .message
            .starts_with("club_speed_mph = 1000000: far outside golf"));
        assert!(warnings[0].message.contains("20–70 m/s"));
    }

    #[test]
    fn the_paper_s_cases_are_golf() {
        // Section VII and MacKenzie's golfer (model.md §5, §6), the Appendix A club.
        let inside = [
            (CLUB_SPEED, 44.704),
            (CLUB_SPEED, 116.5 * 0.44704),
            (DELTA, 0.0784),
            (DELTA, 2.0 * 0.0254),
            (DELTA, 5.0 * 0.0254),
            (XI, 0.6),
            (XI, 1.4),
            (CLUB_LENGTH, 1.092),
            (CLUB_MASS, 0.382),
            (CLUB_CM_DISTANCE, 0.661),
            (ARM_LENGTH, 0.7644),
        ];
        for (range, value) in inside {
            assert!(
                (range.min..=range.max).contains(&value),
                "{} {value}",
                range.what
            );
        }
    }
}
