//! The model of a validated case: its lattice, laws and boundary
//! conditions.

use crate::case::Case;
use crate::lattice::{Lattice, LatticeError};
use crate::laws::contact::ContactLaw;
use crate::laws::material::Springs;
use crate::laws::pairs::PairGeometry;
use crate::model::boundary::DofMap;
use crate::model::crack::CrackLine;
use crate::model::Model;

impl Model {
    /// Builds the model of a case: lattice and laws. Contacts crossing the
    /// initial crack start broken (see [`Model::initial_state`]).
    ///
    /// # Errors
    /// When the plate holds fewer than two rows of two discs.
    pub fn from_case(case: &Case) -> Result<Self, LatticeError> {
        let lattice = Lattice::rectangle(&case.geometry.plate())?;
        let thickness = case.geometry.thickness;
        let law = ContactLaw {
            springs: Springs::from_elastic(case.material, thickness),
        };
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
            ratio: case.loading.ratio,
        })
    }

    /// The boundary conditions of a case's loading.
    pub fn dofs(&self, case: &Case) -> DofMap {
        DofMap::new(
            &self.lattice,
            case.loading.control,
            case.loading.amplitude,
            self.thickness,
        )
    }
}
