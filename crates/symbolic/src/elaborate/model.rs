//! What elaboration produces: the model as flat scalar symbols and
//! expressions, its indexed families and their elements.

use crate::algebra::expr::{ExprId, Pool, SymId};
use crate::error::Loc;

/// An indexed (or scalar) family of declared names.
#[derive(Clone, Debug)]
pub struct Family {
    /// Declared name.
    pub name: String,
    /// Size along each index (empty for a scalar).
    pub dims: Vec<usize>,
    /// Lower bound of each index range (values are `lo..lo+dim`).
    pub lows: Vec<i64>,
    /// The index variable of each dimension, as declared (`ms[j, k]`:
    /// `j`, `k`).
    pub indices: Vec<String>,
    /// First flat element in the table the family belongs to.
    pub start: usize,
    /// Declaration position.
    pub loc: Loc,
    /// For time-varying parameters: the highest rate supplied by the caller.
    pub varying: Option<u8>,
}

impl Family {
    /// Number of scalar elements.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// True for a family with no element (never, for a valid model).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name of the element at flat offset `k`: `psi[1]`, `Phi[0,2]`, or the
    /// family name for a scalar.
    pub fn element_name(&self, k: usize) -> String {
        if self.dims.is_empty() {
            return self.name.clone();
        }
        let idx = self.unflatten(k);
        let parts: Vec<String> = idx.iter().map(|v| v.to_string()).collect();
        format!("{}[{}]", self.name, parts.join(","))
    }

    /// Index values of flat offset `k`.
    pub fn unflatten(&self, mut k: usize) -> Vec<i64> {
        let mut idx = vec![0i64; self.dims.len()];
        for d in (0..self.dims.len()).rev() {
            idx[d] = self.lows[d] + (k % self.dims[d]) as i64;
            k /= self.dims[d];
        }
        idx
    }
}

/// One scalar element of a family.
#[derive(Clone, Debug)]
pub struct Element {
    /// Element name (`psi[1]`).
    pub name: String,
    /// Its symbol.
    pub sym: SymId,
    /// The family it belongs to.
    pub family: usize,
}

/// A velocity of the state.
#[derive(Clone, Debug)]
pub struct Velocity {
    /// Key in state files: the quasi-velocity's name, or the coordinate's
    /// name for an ordinary velocity.
    pub name: String,
    /// Its symbol (`der(x)` for ordinary velocities).
    pub sym: SymId,
    /// The coordinate whose ordinary velocity this is, if it is one.
    pub coord: Option<usize>,
}

/// A table of declared names of one kind.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Families in declaration order.
    pub families: Vec<Family>,
    /// Scalar elements, flattened.
    pub elements: Vec<Element>,
}

impl Table {
    /// Number of scalar elements.
    pub fn len(&self) -> usize {
        self.elements.len()
    }
    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }
}

/// An elaborated model: every quantity a scalar expression in one pool.
#[derive(Clone, Debug)]
pub struct Model {
    /// The model's name.
    pub name: String,
    /// Where the name was written.
    pub name_loc: Loc,
    /// The expression arena.
    pub pool: Pool,
    /// Time `t`, s.
    pub time: SymId,
    /// Parameters.
    pub params: Table,
    /// For each parameter element, the symbols of its declared rates, first
    /// rate first (empty for a constant parameter).
    pub param_rates: Vec<Vec<SymId>>,
    /// Inputs.
    pub inputs: Table,
    /// Generalized coordinates.
    pub coords: Table,
    /// Velocities of the state, in state order.
    pub velocities: Vec<Velocity>,
    /// Declaration positions of quasi-velocity families (empty without).
    pub quasi: Table,
    /// `der(q)` for each coordinate, in terms of state velocities.
    pub kinematics: Vec<ExprId>,
    /// Where each coordinate's kinematics line is (`None`: ordinary velocity).
    pub kinematics_loc: Vec<Option<Loc>>,
    /// Kinetic energy T, J.
    pub kinetic: ExprId,
    /// Potential energy U, J.
    pub potential: ExprId,
    /// Rayleigh dissipation function D, W.
    pub dissipation: ExprId,
    /// Generalized force conjugate to each velocity (for a quasi-velocity:
    /// the force or moment along it; for an ordinary velocity: the force on
    /// its coordinate).
    pub forces: Vec<ExprId>,
    /// Generalized forces given on coordinates that kinematics names; the
    /// derivation projects them on the quasi-velocities through `B`.
    pub coord_forces: Vec<ExprId>,
    /// Small quantities declared by `small(order) { ... }` (family names),
    /// and the truncation order.
    pub small: Option<(Vec<String>, usize)>,
}

impl Model {
    /// The velocities as families keyed like state files: the
    /// quasi-velocity families, then the families of coordinates that keep
    /// their ordinary velocities (`start`: flat indices into the velocity
    /// list).
    pub fn velocity_table(&self) -> Table {
        let mut t = Table::default();
        let mut next = 0usize;
        for f in &self.quasi.families {
            let mut g = f.clone();
            g.start = next;
            next += g.len();
            t.families.push(g);
        }
        for f in &self.coords.families {
            let ordinary = (f.start..f.start + f.len()).all(|c| self.velocities.iter().any(|v| v.coord == Some(c)));
            if ordinary {
                let mut g = f.clone();
                g.start = next;
                next += g.len();
                t.families.push(g);
            }
        }
        t
    }
}
