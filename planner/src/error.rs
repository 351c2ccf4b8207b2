//! Why the planner could not plan: invalid input, named by its field.

use interfaces::GeometryError;

/// A request the planner cannot plan for; the message names the field and what is valid.
///
/// An input that is valid but leaves no feasible grasp (out of reach, hemmed in) is not an
/// error: [`plan`](crate::plan) then returns a plan without a chosen grasp and with the
/// rejection counts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The robot geometry has an unusable value.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A planner option has an unusable value.
    #[error("planner option `{field}` is {value}; expected {valid}")]
    Option {
        /// The option's name.
        field: &'static str,
        /// The value found.
        value: String,
        /// What would be valid.
        valid: &'static str,
    },
    /// Too few points to measure an object.
    #[error("`{field}` holds {count} points; expected at least 3 points of the object")]
    TooFewPoints {
        /// The point list (`object`).
        field: &'static str,
        /// Points found.
        count: usize,
    },
    /// A point with a NaN or infinite coordinate.
    #[error("`{field}[{index}]` is {point:?}; expected finite coordinates in metres")]
    NonFinitePoint {
        /// The point list (`object` or `obstacles`).
        field: &'static str,
        /// Index of the first bad point.
        index: usize,
        /// The point.
        point: [f32; 3],
    },
    /// The support height is not a finite number.
    #[error("`support_height_m` is {0}; expected a finite height in metres")]
    SupportHeight(f64),
    /// The object's points do not span an area in the horizontal plane.
    #[error(
        "`object` points are {shape} in the horizontal plane (largest spread {spread_m:.4} m); \
         expected points covering the object's footprint"
    )]
    DegenerateFootprint {
        /// `"coincident"` or `"collinear"`.
        shape: &'static str,
        /// Largest extent of the points in the horizontal plane, metres.
        spread_m: f64,
    },
    /// The object does not rise above the support.
    #[error(
        "`object` reaches only {top_m:.4} m, not above `support_height_m` {support_m:.4} m; \
         expected object points above the support plane"
    )]
    BelowSupport {
        /// Highest object point, metres.
        top_m: f64,
        /// The support height, metres.
        support_m: f64,
    },
}
