//! The model of a validated case: its lattice, laws and boundary
//! conditions.

use crate::case::{Case, CaseError};
use crate::fracture::growth::{crack_normals, ROW_NORMALS};
use crate::lattice::Lattice;
use crate::laws::contact::ContactLaw;
use crate::laws::material::Springs;
use crate::laws::pairs::PairGeometry;
use crate::model::boundary::DofMap;
use crate::model::crack::CrackLine;
use crate::model::Model;

impl Model {
    /// Builds the model of a case: lattice, laws and the specimen on the
    /// lattice. Contacts crossing the initial crack or a cut start broken
    /// (see [`Model::initial_state`]).
    ///
    /// # Errors
    /// When the outline holds too few discs, or the specimen's regions,
    /// cuts or probes do not fit the lattice
    /// ([`crate::case::on_lattice::resolve`]).
    pub fn from_case(case: &Case) -> Result<Self, CaseError> {
        let lattice = Lattice::fill(&case.outline(), case.geometry.diameter)
            .map_err(|e| CaseError(format!("key 'geometry.diameter': {e}")))?;
        let thickness = case.geometry.thickness;
        let specimen = crate::case::on_lattice::resolve(&lattice, case)?;
        let law = ContactLaw {
            springs: Springs::from_elastic(case.material, thickness),
        };
        let factors = match &case.mesostructure {
            Some(m) => crate::mesostructure::ContactFactors::new(&lattice, m, &case.outline())
                .map_err(CaseError)?,
            None => Default::default(),
        };
        // The aggregates' own α and β, where the case gives them.
        let phase_law = case
            .mesostructure
            .as_ref()
            .and_then(|m| m.aggregates.as_ref())
            .filter(|a| a.alpha.is_some() || a.beta.is_some())
            .and_then(|a| {
                Some(crate::model::PhaseLaw {
                    l2r: crate::laws::damage::L2r {
                        alpha: a.alpha.unwrap_or(case.damage.alpha),
                        beta: a.beta.unwrap_or(case.damage.beta),
                        c: case.damage.c,
                    },
                    contacts: factors.aggregate_contacts(&lattice)?,
                })
            });
        Ok(Self {
            pair_geometry: PairGeometry::new(&lattice),
            crack: CrackLine::centre(&lattice, case.geometry.width),
            initial_crack: case.geometry.crack_half_length,
            paris: case.paris,
            lattice,
            elastic: case.material,
            thickness,
            law,
            l2r: case.damage,
            phase_law,
            ratio: case.loading.ratio,
            // The families every cut runs on (cuts in several directions:
            // their union).
            crack_normals: if case.specimen.cuts.is_empty() {
                if case.specimen.is_plate() {
                    vec![std::f64::consts::FRAC_PI_2]
                } else {
                    ROW_NORMALS.to_vec()
                }
            } else {
                let mut normals: Vec<f64> = Vec::new();
                for cut in &case.specimen.cuts {
                    let along = (cut.to[1] - cut.from[1]).atan2(cut.to[0] - cut.from[0]);
                    for n in crack_normals(along) {
                        if !normals.contains(&n) {
                            normals.push(n);
                        }
                    }
                }
                normals
            },
            nucleation: case.paris.is_some()
                && case.geometry.crack_half_length.is_none()
                && case.specimen.cuts.is_empty(),
            factors,
            specimen,
        })
    }

    /// The boundary conditions of a case's loading.
    pub fn dofs(&self, case: &Case) -> DofMap {
        DofMap::new(
            &self.lattice,
            &self.specimen.boundary,
            case.loading.amplitude,
        )
    }
}
