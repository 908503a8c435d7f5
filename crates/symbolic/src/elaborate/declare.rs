//! Declarations: index ranges, the families of parameters, inputs,
//! coordinates and quasi-velocities with their elements, and the model
//! assembled from its energies, kinematics and forces.

use super::*;
use crate::algebra::expr::{ExprId, SymId, SymKind};
use crate::error::Loc;
use crate::syntax::ast::{self};

impl Elab<'_> {
    pub(super) fn family_dims(&mut self, d: &ast::Decl) -> Option<(Vec<usize>, Vec<i64>)> {
        let mut dims = Vec::new();
        let mut lows = Vec::new();
        let mut elements = 1u64;
        for ix in &d.indices {
            match self.indices.get(&ix.text) {
                Some(&(lo, hi)) => {
                    // Ranges were checked against the terms limit when declared.
                    let n = (hi - lo).max(0) as usize;
                    dims.push(n);
                    lows.push(lo);
                    elements = elements.saturating_mul(n as u64);
                }
                None => {
                    self.err(
                        &ix.loc,
                        format!("undeclared index `{}` (declare it with `index {} in 0..N;`)", ix.text, ix.text),
                    );
                    return None;
                }
            }
        }
        self.count_terms(elements, &d.name.loc, &format!("the family `{}`", d.name.text)).ok()?;
        Some((dims, lows))
    }

    pub(super) fn declare_table(&mut self, decls: &[ast::Decl], which: &str) -> Table {
        let mut table = Table::default();
        for d in decls {
            let fam = table.families.len();
            let kind = match which {
                "parameter" => Kind::Param(fam),
                "input" => Kind::Input(fam),
                "coordinate" => Kind::Coord(fam),
                _ => Kind::Quasi(fam),
            };
            if !self.claim(&d.name, kind) {
                continue;
            }
            let Some((dims, lows)) = self.family_dims(d) else {
                self.names.remove(&d.name.text);
                continue;
            };
            let f = Family {
                name: d.name.text.clone(),
                dims,
                lows,
                indices: d.indices.iter().map(|ix| ix.text.clone()).collect(),
                start: table.elements.len(),
                loc: d.name.loc.clone(),
                varying: d.varying,
            };
            for k in 0..f.len() {
                let name = f.element_name(k);
                let idx = table.elements.len();
                let sk = match which {
                    "parameter" => SymKind::Param(idx),
                    "input" => SymKind::Input(idx),
                    "coordinate" => SymKind::Coord(idx),
                    _ => SymKind::Vel(idx),
                };
                let e = self.pool.symbol_expr(&name, sk);
                let sym = self.pool.as_sym(e).unwrap_or(SymId(0));
                table.elements.push(Element { name, sym, family: fam });
            }
            table.families.push(f);
        }
        table
    }

    pub(super) fn declare(&mut self) {
        let ast = self.ast;
        for ix in &ast.indices {
            let size = ix.hi as i128 - ix.lo as i128;
            if size > self.limits.terms as i128 {
                self.err(
                    &ix.name.loc,
                    format!(
                        "index `{}` has {size} values, more than the limit of {} terms \
                         (raise it with the model item `limits {{ terms: N }}`)",
                        ix.name.text, self.limits.terms
                    ),
                );
                continue;
            }
            if self.claim(&ix.name, Kind::Index) {
                self.indices.insert(ix.name.text.clone(), (ix.lo, ix.hi));
            }
        }
        self.params = self.declare_table(&ast.parameters, "parameter");
        for el in self.params.elements.clone() {
            let order = self.params.families[el.family].varying.unwrap_or(0);
            let mut rates = Vec::new();
            let mut name = el.name.clone();
            for k in 1..=order {
                name = format!("der({name})");
                let e = self.pool.symbol_expr(&name, SymKind::ParamRate(self.param_rates.len(), k));
                rates.push(self.pool.as_sym(e).unwrap_or(SymId(0)));
            }
            self.param_rates.push(rates);
        }
        self.inputs = self.declare_table(&ast.inputs, "input");
        self.coords = self.declare_table(&ast.coordinates, "coordinate");
        if let Some((_, q)) = &ast.quasi_velocities {
            self.quasi = self.declare_table(q, "quasi-velocity");
        }
        let past: Vec<(Loc, String)> = [(&self.coords, "coordinates"), (&self.quasi, "quasi-velocities")]
            .into_iter()
            .filter_map(|(table, what)| self.past_coordinates_limit(table, what))
            .collect();
        for (at, msg) in past {
            self.stopped = true;
            self.err(&at, msg);
        }
        for (i, l) in ast.lets.iter().enumerate() {
            if self.claim(&l.name, Kind::Let(i)) {
                for ix in &l.indices {
                    if !self.indices.contains_key(&ix.text) {
                        self.err(&ix.loc, format!("undeclared index `{}`", ix.text));
                    }
                }
            }
        }
        if ast.coordinates.is_empty() {
            let loc = ast.name.as_ref().map(|n| n.loc.clone()).unwrap_or(Loc::None);
            self.err(&loc, "the model declares no coordinates (`coordinates { ... }`)");
        }
    }

    /// The error where `table` (the coordinates, or the quasi-velocities)
    /// has more elements than the coordinates limit: at the declaration of
    /// the index that sizes its largest family (at the family where no
    /// index does), and its message.
    fn past_coordinates_limit(&self, table: &Table, what: &str) -> Option<(Loc, String)> {
        let n = table.elements.len() as u64;
        if n <= self.limits.coordinates {
            return None;
        }
        let largest = table.families.iter().max_by_key(|f| f.len())?;
        let widest = largest.indices.iter().zip(&largest.dims).max_by_key(|(_, d)| **d).map(|(ix, _)| ix.clone());
        let at = widest
            .as_ref()
            .and_then(|ix| self.ast.indices.iter().find(|d| d.name.text == *ix))
            .map_or_else(|| largest.loc.clone(), |d| d.name.loc.clone());
        let by = widest.map(|ix| format!(" (index `{ix}` sizes `{}`)", largest.name)).unwrap_or_default();
        Some((
            at,
            format!(
                "the model declares {n} {what}{by}, more than the limit of {}: the derivation's work and memory \
                 grow with the square of the count (raise it with the model item `limits {{ coordinates: N }}`)",
                self.limits.coordinates
            ),
        ))
    }

    pub(super) fn finish(&mut self) -> Option<Model> {
        let ast = self.ast;
        let name = ast.name.clone()?;
        if let (Some((loc, _)), None) = (&ast.kinematics, &ast.quasi_velocities) {
            self.err(
                loc,
                "`kinematics` needs `quasi_velocities`: without them every coordinate keeps its ordinary velocity",
            );
            return None;
        }
        if let (Some((loc, _)), None) = (&ast.quasi_velocities, &ast.kinematics) {
            self.err(loc, "`quasi_velocities` need `kinematics { der(q) = ...; }` relating them to the coordinates");
            return None;
        }
        // Quasi-velocities are the first velocities of the state.
        for el in self.quasi.elements.clone() {
            self.velocities.push(Velocity { name: el.name.clone(), sym: el.sym, coord: None });
        }
        self.coord_rate = vec![None; self.coords.len()];
        self.kinematics_loc = vec![None; self.coords.len()];
        if let Some((_, lines)) = &ast.kinematics {
            for k in lines {
                self.kinematic(k);
            }
        }
        // Coordinates that kinematics does not name keep their ordinary velocities.
        for (i, c) in self.coords.elements.clone().iter().enumerate() {
            if self.coord_rate[i].is_some() {
                continue;
            }
            let e = self.pool.symbol_expr(&format!("der({})", c.name), SymKind::Vel(self.velocities.len()));
            let sym = self.pool.as_sym(e).unwrap_or(SymId(0));
            self.velocities.push(Velocity { name: c.name.clone(), sym, coord: Some(i) });
            self.coord_rate[i] = Some(e);
        }
        self.der_mask = self.pool.symbols().iter().enumerate().fold(0u64, |m, (i, s)| match s.kind {
            SymKind::Param(p) if self.param_rates[p].is_empty() => m,
            SymKind::Free(_) => m,
            _ => m | 1u64 << (i % 64),
        });

        let kinetic = match &ast.kinetic {
            Some((_, e)) => self.scalar_item(e),
            None => {
                let loc = ast.end.clone().unwrap_or(name.loc.clone());
                self.err(&loc, "missing `kinetic = ...;`: a model needs its kinetic energy");
                None
            }
        };
        let potential = match &ast.potential {
            Some((_, e)) => self.scalar_item(e),
            None => Some(self.pool.zero()),
        };
        let dissipation = match &ast.dissipation {
            Some((_, e)) => self.scalar_item(e),
            None => Some(self.pool.zero()),
        };
        let zero = self.pool.zero();
        let mut forces = vec![zero; self.velocities.len()];
        let mut coord_forces = vec![zero; self.coords.len()];
        let mut given = vec![false; self.velocities.len() + self.coords.len()];
        for f in &ast.forces {
            self.force(f, &mut forces, &mut coord_forces, &mut given);
        }
        let kinematics: Vec<ExprId> = self.coord_rate.iter().map(|r| r.unwrap_or(zero)).collect();
        let small = ast.small.as_ref().map(|(_, order, names)| {
            for n in names {
                if !matches!(
                    self.names.get(&n.text),
                    Some((Kind::Coord(_) | Kind::Quasi(_) | Kind::Param(_) | Kind::Input(_), _))
                ) {
                    self.err(
                        &n.loc,
                        format!(
                            "`{}` in `small` is not a declared coordinate, quasi-velocity, parameter or input",
                            n.text
                        ),
                    );
                }
            }
            (names.iter().map(|n| n.text.clone()).collect(), *order)
        });
        Some(Model {
            name: name.text.clone(),
            name_loc: name.loc.clone(),
            pool: std::mem::take(&mut self.pool),
            time: self.time,
            params: std::mem::take(&mut self.params),
            param_rates: std::mem::take(&mut self.param_rates),
            inputs: std::mem::take(&mut self.inputs),
            coords: std::mem::take(&mut self.coords),
            velocities: std::mem::take(&mut self.velocities),
            quasi: std::mem::take(&mut self.quasi),
            kinematics,
            kinematics_loc: std::mem::take(&mut self.kinematics_loc),
            kinetic: kinetic?,
            potential: potential?,
            dissipation: dissipation?,
            forces,
            coord_forces,
            small,
        })
    }
}
