//! OpenSim function objects: XML to [`Function`] and back.

use crate::function::{Function, GcvSpline, Knots};
use msk_formats::xml::{Element, Reading, XmlError};

/// The object held by property `prop` of `parent`, in either spelling:
/// 4.x `<SimmSpline name="prop">` or older `<prop><SimmSpline>..</SimmSpline></prop>`.
/// `None` when absent or empty (`<prescribed_function/>`).
pub fn object_property<'e>(parent: &'e Element, prop: &str) -> Option<&'e Element> {
    if let Some(wrapper) = parent.child(prop) {
        return wrapper.children.first();
    }
    parent
        .children
        .iter()
        .find(|c| c.attr("name") == Some(prop) && !c.tag.starts_with("socket_"))
}

/// Read the function held by property `prop` of `parent`; `context`
/// describes where it sits, for messages.
pub fn function_property(
    r: &Reading<'_>,
    parent: &Element,
    prop: &str,
    context: &dyn Fn() -> String,
) -> Result<Option<Function>, XmlError> {
    object_property(parent, prop)
        .map(|e| read_function(r, e, context))
        .transpose()
}

fn numbers(r: &Reading<'_>, e: &Element, tag: &str) -> Result<Vec<f64>, XmlError> {
    r.f64_vec(r.required(e, tag)?)
}

/// Read one function object; its tag is the class.
pub fn read_function(
    r: &Reading<'_>,
    e: &Element,
    context: &dyn Fn() -> String,
) -> Result<Function, XmlError> {
    let bad = |err: crate::function::FunctionError| r.error(e, format!("{err} (in {})", context()));
    Ok(match e.tag.as_str() {
        "Constant" => Function::Constant(r.child_f64_or(e, "value", 0.0)?),
        "LinearFunction" => {
            let c = match e.child("coefficients") {
                Some(c) => r.f64_n::<2>(c)?,
                None => [1.0, 0.0],
            };
            Function::Linear {
                slope: c[0],
                intercept: c[1],
            }
        }
        "SimmSpline" | "NaturalCubicSpline" | "natCubicSpline" => {
            Function::simm_spline(numbers(r, e, "x")?, numbers(r, e, "y")?).map_err(bad)?
        }
        "PiecewiseLinearFunction" => {
            Function::piecewise_linear(numbers(r, e, "x")?, numbers(r, e, "y")?).map_err(bad)?
        }
        "PiecewiseConstantFunction" => {
            Function::piecewise_constant(numbers(r, e, "x")?, numbers(r, e, "y")?).map_err(bad)?
        }
        "PolynomialFunction" => Function::Polynomial(numbers(r, e, "coefficients")?),
        "GCVSpline" => {
            let knots = Knots::new(numbers(r, e, "x")?, numbers(r, e, "y")?, 1).map_err(bad)?;
            let n = knots.x.len();
            let half_order = r.child_f64_or(e, "half_order", 3.0)?;
            let weights = match e.child("weights") {
                Some(w) => r.f64_vec(w)?,
                None => vec![1.0; n],
            };
            let coefficients = numbers(r, e, "coefficients")?;
            if weights.len() != n || coefficients.len() != n || half_order < 1.0 {
                return Err(r.error(
                    e,
                    format!(
                        "expected {n} weights and coefficients and half_order >= 1 (in {})",
                        context()
                    ),
                ));
            }
            Function::GcvSpline(GcvSpline {
                half_order: half_order as usize,
                error_variance: r.child_f64_or(e, "error_variance", 0.0)?,
                knots,
                weights,
                coefficients,
            })
        }
        "MultiplierFunction" => {
            let inner = function_property(r, e, "function", context)?
                .ok_or_else(|| r.error(e, format!("missing <function> (in {})", context())))?;
            Function::Multiplier {
                function: Box::new(inner),
                scale: r.child_f64_or(e, "scale", 1.0)?,
            }
        }
        "StepFunction" => Function::Step {
            start_time: r.child_f64_or(e, "transition_start_time", 0.99)?,
            end_time: r.child_f64_or(e, "transition_end_time", 1.01)?,
            start_value: r.child_f64_or(e, "start_value", 0.0)?,
            end_value: r.child_f64_or(e, "end_value", 1.0)?,
        },
        "Sine" => Function::Sine {
            amplitude: r.child_f64_or(e, "amplitude", 1.0)?,
            omega: r.child_f64_or(e, "omega", 1.0)?,
            phase: r.child_f64_or(e, "phase", 0.0)?,
            offset: r.child_f64_or(e, "offset", 0.0)?,
        },
        other => {
            return Err(r.error(e, format!("unknown function <{other}> in {}", context())));
        }
    })
}

/// Format a number so that reading it back gives the same bits.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "Inf" } else { "-Inf" }.into()
    } else if x == 0.0 && x.is_sign_negative() {
        "-0".into()
    } else if x == x.trunc() && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x:?}")
    }
}

/// Space-separated numbers.
pub fn nums(values: &[f64]) -> String {
    values.iter().map(|&v| num(v)).collect::<Vec<_>>().join(" ")
}

/// `<tag>v</tag>`.
pub fn num_el(tag: &str, v: f64) -> Element {
    Element::new(tag).with_text(num(v))
}

/// `<tag>v1 v2 ...</tag>`.
pub fn nums_el(tag: &str, v: &[f64]) -> Element {
    Element::new(tag).with_text(nums(v))
}

/// The element of a function held by property `prop`, as OpenSim 4.6
/// writes it: `<prop><Class>..</Class></prop>`. The older
/// `<Class name="prop">` form is read but not accepted by every 4.6
/// property (a coupler's `coupled_coordinates_function` fails to load).
pub fn function_element(f: &Function, prop: &str) -> Element {
    Element::new(prop).with_child(function_body(f))
}

fn function_body(f: &Function) -> Element {
    let e = Element::new;
    match f {
        Function::Constant(c) => e("Constant").with_child(num_el("value", *c)),
        Function::Linear { slope, intercept } => {
            e("LinearFunction").with_child(nums_el("coefficients", &[*slope, *intercept]))
        }
        Function::Polynomial(c) => e("PolynomialFunction").with_child(nums_el("coefficients", c)),
        Function::SimmSpline(s) => e("SimmSpline")
            .with_child(nums_el("x", &s.knots.x))
            .with_child(nums_el("y", &s.knots.y)),
        Function::PiecewiseLinear(k) => e("PiecewiseLinearFunction")
            .with_child(nums_el("x", &k.x))
            .with_child(nums_el("y", &k.y)),
        Function::PiecewiseConstant(k) => e("PiecewiseConstantFunction")
            .with_child(nums_el("x", &k.x))
            .with_child(nums_el("y", &k.y)),
        Function::GcvSpline(s) => e("GCVSpline")
            .with_child(Element::new("half_order").with_text(s.half_order.to_string()))
            .with_child(num_el("error_variance", s.error_variance))
            .with_child(nums_el("x", &s.knots.x))
            .with_child(nums_el("y", &s.knots.y))
            .with_child(nums_el("weights", &s.weights))
            .with_child(nums_el("coefficients", &s.coefficients)),
        Function::Multiplier { function, scale } => e("MultiplierFunction")
            .with_child(function_element(function, "function"))
            .with_child(num_el("scale", *scale)),
        Function::Step {
            start_time,
            end_time,
            start_value,
            end_value,
        } => e("StepFunction")
            .with_child(num_el("transition_start_time", *start_time))
            .with_child(num_el("transition_end_time", *end_time))
            .with_child(num_el("start_value", *start_value))
            .with_child(num_el("end_value", *end_value)),
        Function::Sine {
            amplitude,
            omega,
            phase,
            offset,
        } => e("Sine")
            .with_child(num_el("amplitude", *amplitude))
            .with_child(num_el("omega", *omega))
            .with_child(num_el("phase", *phase))
            .with_child(num_el("offset", *offset)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use msk_formats::xml::{parse_f64, Document};
    use std::path::Path;

    #[test]
    fn numbers_round_trip_exactly() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -3.0,
            0.1,
            1.0 / 3.0,
            1e-20,
            6.02e23,
            -2.5e-7,
        ] {
            let back = parse_f64(&num(x)).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {}", num(x));
        }
        assert_eq!(parse_f64(&num(f64::INFINITY)), Some(f64::INFINITY));
    }

    #[test]
    fn both_spellings_of_a_function_property() {
        let old = "<T><function><LinearFunction><coefficients>2 1</coefficients></LinearFunction></function></T>";
        let new = "<T><LinearFunction name=\"function\"><coefficients>2 1</coefficients></LinearFunction></T>";
        let r = Reading {
            path: Path::new("f.osim"),
        };
        for text in [old, new] {
            let doc = Document::parse(text, Path::new("f.osim")).unwrap();
            let f = function_property(&r, &doc.root, "function", &|| "test".into())
                .unwrap()
                .unwrap();
            assert_eq!(
                f,
                Function::Linear {
                    slope: 2.0,
                    intercept: 1.0
                }
            );
        }
    }
}
