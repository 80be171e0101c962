//! The algorithms as command-line values (`--algo`, `--algos`): the core's
//! [`Algorithm`] knows nothing of clap; this is where it learns its names.

use clap::ValueEnum;
use clap::builder::PossibleValue;

use crate::planner::Algorithm;

impl ValueEnum for Algorithm {
    fn value_variants<'a>() -> &'a [Self] {
        &Algorithm::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let value = PossibleValue::new(self.name());
        Some(match self {
            Algorithm::QlearnTime => value.help("Q-learning with minus the step's flight time as reward"),
            Algorithm::IiwdPaper => {
                value.help("IIWD as the paper prints it (the paper preset over the mission's [iiwd] numbers)")
            }
            _ => value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_algorithm_parses_from_its_name_and_nothing_else_does() {
        for a in Algorithm::ALL {
            assert_eq!(Algorithm::from_str(a.name(), false), Ok(a));
            assert_eq!(Algorithm::from_name(a.name()), Some(a));
        }
        assert!(Algorithm::from_str("sa", false).is_err());
    }
}
