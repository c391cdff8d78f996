//! A monomial: exponents of every variable, and at most one inertial parameter.

/// Largest number of variables a model may use.
pub const MAX_SLOTS: usize = 48;

/// Index of an inertial parameter in a model's parameter table; `NONE` for a geometric
/// monomial. Model expressions are linear in the parameters, so a monomial holds at most one.
pub type ParamId = u16;
/// The parameter id of a monomial without parameter.
pub const NONE: ParamId = u16::MAX;

/// `coefficient × param × Π var_slot^exps[slot]`, without the coefficient.
///
/// Ordered parameter first, so that the terms of a polynomial group by parameter.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Mono {
    /// The parameter, or [`NONE`].
    pub param: ParamId,
    /// Exponent of every variable, by slot.
    pub exps: [u8; MAX_SLOTS],
}

impl std::fmt::Debug for Mono {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let nz: Vec<(usize, u8)> = self
            .exps
            .iter()
            .enumerate()
            .filter(|(_, &e)| e > 0)
            .map(|(i, &e)| (i, e))
            .collect();
        write!(f, "Mono(p={}, {:?})", self.param, nz)
    }
}

impl Mono {
    /// The monomial `1`.
    pub const ONE: Mono = Mono {
        param: NONE,
        exps: [0; MAX_SLOTS],
    };

    /// The variable at `slot`.
    pub fn var(slot: usize) -> Mono {
        let mut m = Mono::ONE;
        m.exps[slot] = 1;
        m
    }

    /// The parameter `id` alone.
    pub fn param(id: ParamId) -> Mono {
        Mono {
            param: id,
            exps: [0; MAX_SLOTS],
        }
    }

    /// Whether the monomial holds a parameter.
    pub fn has_param(&self) -> bool {
        self.param != NONE
    }

    /// The product, or `None` if both carry a parameter (never built by the model: it is
    /// linear in the parameters) or an exponent would overflow.
    pub fn mul(&self, other: &Mono) -> Option<Mono> {
        let param = match (self.has_param(), other.has_param()) {
            (true, true) => return None,
            (true, false) => self.param,
            _ => other.param,
        };
        let mut exps = self.exps;
        for (e, o) in exps.iter_mut().zip(other.exps.iter()) {
            *e = e.checked_add(*o)?;
        }
        Some(Mono { param, exps })
    }

    /// The monomial without its parameter.
    pub fn without_param(&self) -> Mono {
        Mono {
            param: NONE,
            exps: self.exps,
        }
    }
}
