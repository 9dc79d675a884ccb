//! Lepton expressions, as OpenSim's expression-based components parse them
//! (`ExpressionBasedBushingForce`'s `Mx_expression` ... `Fz_expression`).
//!
//! The grammar of Lepton (`Lepton::Parser`): numbers (with exponents),
//! variables, `+ - * / ^`, unary minus, parentheses and Lepton's functions
//! `sqrt exp log sin cos sec csc tan cot asin acos atan atan2 sinh cosh tanh
//! erf erfc step delta square cube recip min max abs floor ceil select`.
//! `^` binds tightest and to the right (`2^3^2` = 2^9), then unary minus
//! (`-x^2` = -(x^2)), then `* /`, then `+ -`, left to right. Whitespace is
//! ignored, as OpenSim strips it before parsing. Variables are resolved to
//! indices when parsing, so [`Expression::eval`] allocates nothing.

use std::fmt;

/// A parsed expression over a fixed list of variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Expression {
    /// The text as given.
    pub text: String,
    root: Node,
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Number(f64),
    Variable(usize),
    Negate(Box<Node>),
    Binary(Op, Box<Node>, Box<Node>),
    Call(Func, Vec<Node>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Func {
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Sec,
    Csc,
    Tan,
    Cot,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sinh,
    Cosh,
    Tanh,
    Erf,
    Erfc,
    Step,
    Delta,
    Square,
    Cube,
    Recip,
    Min,
    Max,
    Abs,
    Floor,
    Ceil,
    Select,
}

impl Func {
    fn from_name(name: &str) -> Option<(Func, usize)> {
        use Func::*;
        Some(match name {
            "sqrt" => (Sqrt, 1),
            "exp" => (Exp, 1),
            "log" => (Log, 1),
            "sin" => (Sin, 1),
            "cos" => (Cos, 1),
            "sec" => (Sec, 1),
            "csc" => (Csc, 1),
            "tan" => (Tan, 1),
            "cot" => (Cot, 1),
            "asin" => (Asin, 1),
            "acos" => (Acos, 1),
            "atan" => (Atan, 1),
            "atan2" => (Atan2, 2),
            "sinh" => (Sinh, 1),
            "cosh" => (Cosh, 1),
            "tanh" => (Tanh, 1),
            "erf" => (Erf, 1),
            "erfc" => (Erfc, 1),
            "step" => (Step, 1),
            "delta" => (Delta, 1),
            "square" => (Square, 1),
            "cube" => (Cube, 1),
            "recip" => (Recip, 1),
            "min" => (Min, 2),
            "max" => (Max, 2),
            "abs" => (Abs, 1),
            "floor" => (Floor, 1),
            "ceil" => (Ceil, 1),
            "select" => (Select, 3),
            _ => return None,
        })
    }
}

/// Why an expression could not be parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("expression {text:?}: {message} at character {at}")]
pub struct ExpressionError {
    /// The expression.
    pub text: String,
    /// What is wrong.
    pub message: String,
    /// Character offset (after whitespace is removed).
    pub at: usize,
}

struct Parser<'a> {
    s: Vec<char>,
    i: usize,
    text: &'a str,
    variables: &'a [&'a str],
}

impl Parser<'_> {
    fn error<T>(&self, message: impl Into<String>) -> Result<T, ExpressionError> {
        Err(ExpressionError {
            text: self.text.to_string(),
            message: message.into(),
            at: self.i,
        })
    }

    fn peek(&self) -> Option<char> {
        self.s.get(self.i).copied()
    }

    fn expr(&mut self) -> Result<Node, ExpressionError> {
        let mut left = self.term()?;
        while let Some(c @ ('+' | '-')) = self.peek() {
            self.i += 1;
            let right = self.term()?;
            let op = if c == '+' { Op::Add } else { Op::Sub };
            left = Node::Binary(op, Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn term(&mut self) -> Result<Node, ExpressionError> {
        let mut left = self.unary()?;
        while let Some(c @ ('*' | '/')) = self.peek() {
            self.i += 1;
            let right = self.unary()?;
            let op = if c == '*' { Op::Mul } else { Op::Div };
            left = Node::Binary(op, Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Node, ExpressionError> {
        if self.peek() == Some('-') {
            self.i += 1;
            return Ok(Node::Negate(Box::new(self.unary()?)));
        }
        self.power()
    }

    fn power(&mut self) -> Result<Node, ExpressionError> {
        let base = self.primary()?;
        if self.peek() == Some('^') {
            self.i += 1;
            let exponent = self.unary()?;
            return Ok(Node::Binary(Op::Pow, Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Node, ExpressionError> {
        match self.peek() {
            None => self.error("unexpected end"),
            Some('(') => {
                self.i += 1;
                let e = self.expr()?;
                if self.peek() != Some(')') {
                    return self.error("expected ')'");
                }
                self.i += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => self.name(),
            Some(c) => self.error(format!("unexpected '{c}'")),
        }
    }

    fn number(&mut self) -> Result<Node, ExpressionError> {
        let start = self.i;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit() || c == '.') {
            self.i += 1;
        }
        if matches!(self.peek(), Some('e' | 'E')) {
            let save = self.i;
            self.i += 1;
            if matches!(self.peek(), Some('+' | '-')) {
                self.i += 1;
            }
            if matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
                while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
                    self.i += 1;
                }
            } else {
                self.i = save;
            }
        }
        let t: String = self.s[start..self.i].iter().collect();
        match t.parse::<f64>() {
            Ok(v) => Ok(Node::Number(v)),
            Err(_) => {
                self.i = start;
                self.error(format!("bad number '{t}'"))
            }
        }
    }

    fn name(&mut self) -> Result<Node, ExpressionError> {
        let start = self.i;
        while matches!(self.peek(), Some(c) if c.is_alphanumeric() || c == '_') {
            self.i += 1;
        }
        let name: String = self.s[start..self.i].iter().collect();
        if self.peek() == Some('(') {
            let Some((func, arity)) = Func::from_name(&name) else {
                self.i = start;
                return self.error(format!("unknown function '{name}'"));
            };
            self.i += 1;
            let mut args = vec![self.expr()?];
            while self.peek() == Some(',') {
                self.i += 1;
                args.push(self.expr()?);
            }
            if self.peek() != Some(')') {
                return self.error("expected ')'");
            }
            self.i += 1;
            if args.len() != arity {
                self.i = start;
                return self.error(format!(
                    "{name} takes {arity} argument(s), not {}",
                    args.len()
                ));
            }
            return Ok(Node::Call(func, args));
        }
        match self.variables.iter().position(|v| *v == name) {
            Some(k) => Ok(Node::Variable(k)),
            None => {
                self.i = start;
                self.error(format!(
                    "unknown variable '{name}' (known: {})",
                    self.variables.join(", ")
                ))
            }
        }
    }
}

impl Expression {
    /// Parses `text` with the variables `variables` (their order is the
    /// order of [`Expression::eval`]'s values).
    pub fn parse(text: &str, variables: &[&str]) -> Result<Self, ExpressionError> {
        let s: Vec<char> = text.chars().filter(|c| !c.is_whitespace()).collect();
        let mut p = Parser {
            s,
            i: 0,
            text,
            variables,
        };
        let root = p.expr()?;
        if p.i != p.s.len() {
            return p.error("unexpected text after the expression");
        }
        Ok(Self {
            text: text.to_string(),
            root,
        })
    }

    /// The value with `values[k]` for the k-th variable.
    pub fn eval(&self, values: &[f64]) -> f64 {
        eval(&self.root, values)
    }
}

impl fmt::Display for Expression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

fn eval(n: &Node, v: &[f64]) -> f64 {
    match n {
        Node::Number(x) => *x,
        Node::Variable(k) => v[*k],
        Node::Negate(a) => -eval(a, v),
        Node::Binary(op, a, b) => {
            let (a, b) = (eval(a, v), eval(b, v));
            match op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Pow => a.powf(b),
            }
        }
        Node::Call(func, args) => {
            let x = eval(&args[0], v);
            let arg = |k: usize| eval(&args[k], v);
            match func {
                Func::Sqrt => x.sqrt(),
                Func::Exp => x.exp(),
                Func::Log => x.ln(),
                Func::Sin => x.sin(),
                Func::Cos => x.cos(),
                Func::Sec => 1.0 / x.cos(),
                Func::Csc => 1.0 / x.sin(),
                Func::Tan => x.tan(),
                Func::Cot => 1.0 / x.tan(),
                Func::Asin => x.asin(),
                Func::Acos => x.acos(),
                Func::Atan => x.atan(),
                Func::Atan2 => x.atan2(arg(1)),
                Func::Sinh => x.sinh(),
                Func::Cosh => x.cosh(),
                Func::Tanh => x.tanh(),
                Func::Erf => erf(x),
                Func::Erfc => 1.0 - erf(x),
                Func::Step => {
                    if x >= 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                }
                Func::Delta => {
                    if x == 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                }
                Func::Square => x * x,
                Func::Cube => x * x * x,
                Func::Recip => 1.0 / x,
                Func::Min => x.min(arg(1)),
                Func::Max => x.max(arg(1)),
                Func::Abs => x.abs(),
                Func::Floor => x.floor(),
                Func::Ceil => x.ceil(),
                Func::Select => {
                    if x != 0.0 {
                        arg(1)
                    } else {
                        arg(2)
                    }
                }
            }
        }
    }
}

/// The error function to about 1e-15: its Maclaurin series below |x| = 2,
/// the continued fraction of erfc (modified Lentz) above.
fn erf(x: f64) -> f64 {
    let ax = x.abs();
    if ax < 2.0 {
        // Maclaurin series: 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1)).
        let mut term = ax;
        let mut sum = ax;
        let x2 = ax * ax;
        let mut n = 0.0;
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -x2 / n;
            sum += term / (2.0 * n + 1.0);
        }
        let r = sum * std::f64::consts::FRAC_2_SQRT_PI;
        return r.copysign(x);
    }
    // Continued fraction for erfc (Lentz), converging fast for |x| >= 2.
    let tiny = 1e-300;
    let mut f = ax;
    let mut c = ax;
    let mut d = 0.0;
    for k in 1..200 {
        let a = k as f64 / 2.0;
        d = ax + a * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = ax + a / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    let erfc = (-ax * ax).exp() / (f * std::f64::consts::PI.sqrt());
    (1.0 - erfc).copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: [&str; 2] = ["theta_x", "delta_x"];

    fn ev(t: &str, v: &[f64]) -> f64 {
        Expression::parse(t, &V).expect(t).eval(v)
    }

    #[test]
    fn precedence_and_associativity_as_lepton() {
        assert_eq!(ev("1+2*3", &[0.0, 0.0]), 7.0);
        assert_eq!(ev("2^3^2", &[0.0, 0.0]), 512.0);
        assert_eq!(ev("-theta_x^2", &[3.0, 0.0]), -9.0);
        assert_eq!(ev("2^-1", &[0.0, 0.0]), 0.5);
        assert_eq!(ev("8/2/2", &[0.0, 0.0]), 2.0);
        assert_eq!(ev("1 - 2 - 3", &[0.0, 0.0]), -4.0);
        assert_eq!(ev("1.5e2*delta_x", &[0.0, 2.0]), 300.0);
        assert_eq!(ev("2.5E-1", &[0.0, 0.0]), 0.25);
    }

    #[test]
    fn functions() {
        let x = 0.3;
        assert!((ev("exp(theta_x)-1", &[x, 0.0]) - (x.exp() - 1.0)).abs() < 1e-15);
        assert_eq!(ev("step(theta_x)*10+step(-theta_x)", &[x, 0.0]), 10.0);
        assert_eq!(ev("select(delta_x, 1, 2)", &[0.0, 0.0]), 2.0);
        assert_eq!(ev("min(theta_x, delta_x)", &[1.0, -1.0]), -1.0);
        assert_eq!(ev("square(theta_x)+cube(delta_x)", &[2.0, 2.0]), 12.0);
        assert!(
            (ev("atan2(theta_x, delta_x)", &[1.0, 1.0]) - std::f64::consts::FRAC_PI_4).abs()
                < 1e-15
        );
        // erf against known values (Abramowitz-Stegun table 7.1).
        for (x, e) in [
            (0.5, 0.520_499_877_813_046_5),
            (1.0, 0.842_700_792_949_714_9),
            (2.5, 0.999_593_047_982_555),
        ] {
            assert!((erf(x) - e).abs() < 1e-14, "erf({x}) = {}", erf(x));
            assert!((erf(-x) + e).abs() < 1e-14);
        }
    }

    #[test]
    fn errors_name_the_problem() {
        for (t, m) in [
            ("1+", "unexpected end"),
            ("foo(1)", "unknown function"),
            ("theta_y", "unknown variable"),
            ("min(1)", "takes 2"),
            ("(1", "expected ')'"),
            ("1)", "unexpected text"),
        ] {
            let e = Expression::parse(t, &V).expect_err(t);
            assert!(e.to_string().contains(m), "{t}: {e}");
        }
    }
}
