//! `steerbench design`: a designer's question as a manifest. A vehicle (wheelbase, track, the
//! largest inner angle), the mechanisms to consider, a transmission floor and the alignment
//! become the manifest that answers it: every configuration of each mechanism, both turns, the
//! bounds that scale with the vehicle (docs/model.md#design-variables), and the committed best
//! pipeline, DE then least-squares SQP then the minimax refinement (shares 0.5, 0.2, 0.3), on a
//! few seeds. The manifest is written beside the results, so `steerbench run` of it reproduces
//! every design.

use crate::model::{Alignment, Mechanism, Vehicle};

/// A length unit a designer writes (`260cm`, `2.6m`, `2600mm`, `102in`); plain numbers are cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthUnit {
    /// Its symbol.
    pub name: &'static str,
    /// Centimetres per unit.
    pub cm: f64,
}

/// The units [`parse_length`] knows, longest symbol first.
const UNITS: [LengthUnit; 4] = [
    LengthUnit {
        name: "mm",
        cm: 0.1,
    },
    LengthUnit {
        name: "cm",
        cm: 1.0,
    },
    LengthUnit {
        name: "in",
        cm: 2.54,
    },
    LengthUnit {
        name: "m",
        cm: 100.0,
    },
];

/// A positive length with its unit: `(centimetres, unit)`.
pub fn parse_length(text: &str) -> Result<(f64, LengthUnit), String> {
    let text = text.trim();
    let (number, unit) = UNITS
        .iter()
        .find_map(|u| text.strip_suffix(u.name).map(|n| (n.trim(), *u)))
        .unwrap_or((text, UNITS[1]));
    let value: f64 = number.parse().map_err(|_| {
        format!("{text:?} is not a length: a number with mm, cm, m or in (cm without a unit)")
    })?;
    if !(value.is_finite() && value > 0.0) {
        return Err(format!("{text:?} must be a positive length"));
    }
    Ok((value * unit.cm, unit))
}

/// What a designer asks.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRequest {
    /// The vehicle (track, wheelbase and largest inner angle given; the pivot as the paper's,
    /// its height scaled with the track).
    pub vehicle: Vehicle,
    /// The kingpin offset (cm) the designer gave: the vehicle's `track` is then the kingpin
    /// distance `w`, the wheel track less twice this; 0 when the track given was `w`.
    pub kingpin_offset_cm: f64,
    /// The mechanisms to consider (at least one).
    pub mechanisms: Vec<Mechanism>,
    /// The transmission floor (degrees), if any.
    pub floor_deg: Option<f64>,
    /// How the linkage is assembled.
    pub alignment: Alignment,
    /// The tolerance box every design is analysed over as built (length in cm, angle in
    /// degrees; docs/tolerance.md), with the toe re-set at assembly; `None` for no analysis.
    pub tolerance: Option<(f64, f64)>,
    /// Seeds per configuration (the manifest's replicates).
    pub seeds: u64,
    /// Evaluations per run.
    pub budget: u64,
}

/// The manifest of a request (TOML text, read back by the ordinary manifest reader).
pub fn manifest_text(request: &DesignRequest) -> String {
    let v = &request.vehicle;
    let names: Vec<String> = request
        .mechanisms
        .iter()
        .map(|m| format!("\"{}\"", m.name()))
        .collect();
    let mechanism = if names.len() == 1 {
        format!("mechanism = {}\n", names[0])
    } else {
        String::new()
    };
    let sweep = if names.len() == 1 {
        String::new()
    } else {
        format!("\n[sweep]\nmechanism = [{}]\n", names.join(", "))
    };
    let floor = request
        .floor_deg
        .map_or(String::new(), |f| format!("min_transmission_deg = {f:?}\n"));
    let tolerance = request.tolerance.map_or(String::new(), |(length, angle)| {
        format!(
            "\n# Every design analysed as built (docs/tolerance.md): each built length within \
             {length} cm, each arm angle within {angle} deg, the adjustable tie rod re-set.\n\
             [tolerance]\nlength = {length:?}\nangle = {angle:?}\nadjust = \"toe\"\n"
        )
    });
    let offset = request.kingpin_offset_cm;
    let track_words = if offset > 0.0 {
        format!(
            "wheel track {} cm with a kingpin offset of {offset} cm (kingpins {} cm apart)",
            v.track + 2.0 * offset,
            v.track
        )
    } else {
        format!("track {} cm", v.track)
    };
    format!(
        "# Written by `steerbench design`; `steerbench run` of it reproduces every design.\n\
         name = \"design\"\n\
         description = \"A steering linkage for a vehicle of wheelbase {wheelbase} cm and \
         {track_words}: every configuration of {list}, both turns{floor_words}, alignment {alignment}\"\n\
         {mechanism}seed = 2018\nreplicates = {seeds}\nconfigurations = \"all\"\nbudget = {budget}\n\n\
         [vehicle]\n# Kingpin to kingpin (docs/model.md's w).\ntrack = {track:?}\nwheelbase = {wheelbase:?}\nmax_inner_deg = {inner:?}\n\n\
         [objective]\nturns = \"both\"\nalignment = \"{alignment}\"\n{floor}{tolerance}{sweep}\n\
         [[solver]]\nname = \"de-stage\"\nkind = \"de\"\nstandalone = false\n\n\
         [[solver]]\nname = \"sqp\"\nkind = \"sqp\"\nstandalone = false\n\n\
         [[solver]]\nname = \"sqp-minimax\"\nkind = \"sqp\"\nobjective = \"minimax\"\nstandalone = false\n\n\
         [[solver]]\nname = \"de+sqp+minimax\"\nkind = \"chain\"\n\
         stages = [\"de-stage\", \"sqp\", \"sqp-minimax\"]\nshares = [0.5, 0.2, 0.3]\n",
        wheelbase = v.wheelbase,
        track = v.track,
        inner = v.max_inner_deg,
        list = request
            .mechanisms
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", "),
        floor_words = request
            .floor_deg
            .map_or(String::new(), |f| format!(", a {f} deg transmission floor")),
        alignment = request.alignment.as_str(),
        seeds = request.seeds,
        budget = request.budget,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kingpin_offset_moves_the_kingpins_in_from_the_wheel_track() {
        // A wheel track of 150 cm and kingpins 5 cm in from each wheel: w = 140 cm, the model's
        // track (eq. 1's w).
        let request = DesignRequest {
            vehicle: Vehicle {
                track: 150.0 - 2.0 * 5.0,
                wheelbase: 260.0,
                ..Vehicle::default()
            },
            kingpin_offset_cm: 5.0,
            mechanisms: vec![Mechanism::PAPER],
            floor_deg: Some(35.0),
            alignment: Alignment::Toe,
            tolerance: Some((0.05, 0.1)),
            seeds: 1,
            budget: 100,
        };
        let text = manifest_text(&request);
        let manifest =
            crate::experiment::manifest::parse(std::path::Path::new("design.toml"), &text).unwrap();
        assert_eq!(manifest.vehicle.track, 140.0);
        let tolerance = manifest.tolerance.expect("a [tolerance] table");
        assert_eq!((tolerance.length, tolerance.angle), (0.05, 0.1));
        assert!(
            text.contains("wheel track 150 cm with a kingpin offset of 5 cm"),
            "{text}"
        );
    }

    #[test]
    fn lengths_in_every_unit() {
        assert_eq!(parse_length("260cm").unwrap().0, 260.0);
        assert_eq!(parse_length("2.6m").unwrap().0, 260.0);
        assert_eq!(parse_length("2600 mm").unwrap().0, 260.0);
        assert_eq!(parse_length("150").unwrap().1.name, "cm");
        assert!((parse_length("10in").unwrap().0 - 25.4).abs() < 1e-12);
        assert!(parse_length("-3m").is_err());
        assert!(parse_length("tall").unwrap_err().contains("not a length"));
    }
}
