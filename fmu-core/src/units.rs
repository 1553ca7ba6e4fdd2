//! SI units for every domain: the base units (kg, m, s, A, K, mol, cd, and rad, which FMI
//! counts among them) and common derived units of mechanics, electricity, thermodynamics and
//! fluids, with display units where hosts expect one. Each is built with the `const` builder
//! of [`Unit`], which a model uses the same way for a unit of its own (see [`Unit`]).
//!
//! Names follow the Modelica convention FMI tools share (`N.m`, `m/s2`, `Ohm`, `degC`).

pub use crate::declaration::{BaseUnit, DisplayUnit, Unit};

const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

// The base units.
pub const DIMENSIONLESS: Unit = Unit::new("1");
pub const KILOGRAM: Unit = Unit::new("kg").kg(1);
pub const METRE: Unit = Unit::new("m").m(1);
pub const SECOND: Unit = Unit::new("s").s(1);
pub const AMPERE: Unit = Unit::new("A").ampere(1);
/// Kelvin, shown in degrees Celsius by hosts that offer display units.
pub const KELVIN: Unit = Unit::new("K")
    .kelvin(1)
    .display_units(&[DisplayUnit::with_offset("degC", 1.0, -273.15)]);
pub const MOLE: Unit = Unit::new("mol").mol(1);
pub const CANDELA: Unit = Unit::new("cd").cd(1);
pub const RADIAN: Unit = Unit::new("rad")
    .rad(1)
    .display_units(&[DisplayUnit::new("deg", DEG_PER_RAD)]);

/// A temperature declared in degrees Celsius: K = degC + 273.15 (a unit with an offset).
pub const DEGREE_CELSIUS: Unit = Unit::new("degC").kelvin(1).offset(273.15);

// Kinematics.
pub const PER_SECOND: Unit = Unit::new("1/s").s(-1);
pub const METRE_PER_SECOND: Unit = Unit::new("m/s").m(1).s(-1);
pub const METRE_PER_SECOND2: Unit = Unit::new("m/s2").m(1).s(-2);
pub const RADIAN_PER_SECOND: Unit = Unit::new("rad/s")
    .s(-1)
    .rad(1)
    .display_units(&[DisplayUnit::new("deg/s", DEG_PER_RAD)]);
pub const RADIAN_PER_SECOND2: Unit = Unit::new("rad/s2")
    .s(-2)
    .rad(1)
    .display_units(&[DisplayUnit::new("deg/s2", DEG_PER_RAD)]);

// Mechanics.
pub const NEWTON: Unit = Unit::new("N").kg(1).m(1).s(-2);
pub const NEWTON_METRE: Unit = Unit::new("N.m").kg(1).m(2).s(-2);
pub const JOULE: Unit = Unit::new("J").kg(1).m(2).s(-2);
pub const WATT: Unit = Unit::new("W").kg(1).m(2).s(-3);
pub const KILOGRAM_METRE2: Unit = Unit::new("kg.m2").kg(1).m(2);
/// Pressure, shown in bar by hosts that offer display units.
pub const PASCAL: Unit = Unit::new("Pa")
    .kg(1)
    .m(-1)
    .s(-2)
    .display_units(&[DisplayUnit::new("bar", 1e-5)]);

// Gains of the controllers: what a unit of error asks of an actuator.
pub const NEWTON_PER_METRE: Unit = NEWTON.per(METRE, "N/m");
pub const NEWTON_SECOND_PER_METRE: Unit = Unit::new("N.s/m").kg(1).s(-1);
pub const NEWTON_PER_RADIAN: Unit = NEWTON.per(RADIAN, "N/rad");
pub const NEWTON_SECOND_PER_RADIAN: Unit = Unit::new("N.s/rad").kg(1).m(1).s(-1).rad(-1);
pub const NEWTON_METRE_PER_RADIAN: Unit = NEWTON_METRE.per(RADIAN, "N.m/rad");
pub const NEWTON_METRE_SECOND_PER_RADIAN: Unit = Unit::new("N.m.s/rad").kg(1).m(2).s(-1).rad(-1);

// Electricity.
pub const COULOMB: Unit = AMPERE.times(SECOND, "C");
pub const VOLT: Unit = WATT.per(AMPERE, "V");
pub const OHM: Unit = VOLT.per(AMPERE, "Ohm");
pub const FARAD: Unit = COULOMB.per(VOLT, "F");
pub const HENRY: Unit = Unit::new("H").kg(1).m(2).s(-2).ampere(-2);
pub const VOLT_PER_SECOND: Unit = VOLT.per(SECOND, "V/s");
pub const AMPERE_PER_SECOND: Unit = AMPERE.per(SECOND, "A/s");

// Thermodynamics and chemistry.
/// Heat capacity (and entropy).
pub const JOULE_PER_KELVIN: Unit = JOULE.per(KELVIN, "J/K");
pub const KELVIN_PER_SECOND: Unit = Unit::new("K/s").kelvin(1).s(-1);
pub const WATT_PER_KELVIN: Unit = WATT.per(KELVIN, "W/K");
pub const MOLE_PER_SECOND: Unit = MOLE.per(SECOND, "mol/s");
pub const KILOGRAM_PER_SECOND: Unit = KILOGRAM.per(SECOND, "kg/s");
pub const METRE3: Unit = Unit::new("m3").m(3);
pub const PER_SECOND2: Unit = Unit::new("1/s2").s(-2);

/// Each unit a state may have, with the unit of its time derivative (the unit per second).
const PER_SECOND_TABLE: &[(Unit, Unit)] = &[
    (DIMENSIONLESS, PER_SECOND),
    (PER_SECOND, PER_SECOND2),
    (METRE, METRE_PER_SECOND),
    (METRE_PER_SECOND, METRE_PER_SECOND2),
    (RADIAN, RADIAN_PER_SECOND),
    (RADIAN_PER_SECOND, RADIAN_PER_SECOND2),
    (KILOGRAM, KILOGRAM_PER_SECOND),
    (MOLE, MOLE_PER_SECOND),
    (KELVIN, KELVIN_PER_SECOND),
    // A rate of change of a temperature in degC is one in K/s: the offset drops out.
    (DEGREE_CELSIUS, KELVIN_PER_SECOND),
    (VOLT, VOLT_PER_SECOND),
    (AMPERE, AMPERE_PER_SECOND),
    (COULOMB, AMPERE),
    (JOULE, WATT),
];

/// Whether two names are the same (`==` of `str`, which a `const fn` cannot call).
pub(crate) const fn same_name(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The unit of the time derivative of a quantity in `unit`: the unit per second, so that a
/// state's derivative cannot be declared in a wrong one. A unit without an entry in the
/// table stops the build (a compile error where the declaration is evaluated): add the
/// pair above.
pub const fn per_second(unit: Unit) -> Unit {
    let mut i = 0;
    while i < PER_SECOND_TABLE.len() {
        if same_name(PER_SECOND_TABLE[i].0.name, unit.name) {
            return PER_SECOND_TABLE[i].1;
        }
        i += 1;
    }
    panic!("fmu_core::units::per_second: no unit per second is known for this state's unit; add it to PER_SECOND_TABLE")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_units_have_the_si_exponents_of_their_definition() {
        // V = W/A = kg.m2.s-3.A-1, Ohm = V/A, F = C/V = s4.A2/(kg.m2), H = Ohm.s.
        assert_eq!(VOLT, Unit::new("V").kg(1).m(2).s(-3).ampere(-1));
        assert_eq!(OHM, Unit::new("Ohm").kg(1).m(2).s(-3).ampere(-2));
        assert_eq!(FARAD, Unit::new("F").kg(-1).m(-2).s(4).ampere(2));
        assert_eq!(HENRY.base, OHM.times(SECOND, "H").base);
        assert_eq!(
            JOULE_PER_KELVIN.base,
            Unit::new("").kg(1).m(2).s(-2).kelvin(-1).base
        );
        assert_eq!(COULOMB.base, Unit::new("").s(1).ampere(1).base);
        // Time constants: Ohm.F = s, H/Ohm = s.
        assert!(OHM.times(FARAD, "").base.same_dimension(&SECOND.base));
        assert!(HENRY.per(OHM, "").base.same_dimension(&SECOND.base));
    }

    #[test]
    fn factors_multiply_and_offsets_stay_with_their_unit() {
        let km = Unit::new("km").m(1).factor(1000.0);
        let hour = Unit::new("h").s(1).factor(3600.0);
        let speed = km.per(hour, "km/h");
        assert!((speed.base.factor - 1.0 / 3.6).abs() < 1e-15);
        assert!(speed.base.same_dimension(&METRE_PER_SECOND.base));
        assert_eq!(DEGREE_CELSIUS.base.offset, 273.15);
        assert!(DEGREE_CELSIUS.base.same_dimension(&KELVIN.base));
        let display = KELVIN.display_units[0];
        assert_eq!(
            (display.name, display.factor, display.offset),
            ("degC", 1.0, -273.15)
        );
    }

    #[test]
    #[should_panic(expected = "offset")]
    fn a_unit_with_an_offset_cannot_be_multiplied() {
        let _ = DEGREE_CELSIUS.times(METRE, "degC.m");
    }

    #[test]
    fn each_unit_per_second_has_the_base_unit_divided_by_a_second() {
        for (unit, derivative) in PER_SECOND_TABLE {
            let expected = BaseUnit {
                s: unit.base.s - 1,
                offset: 0.0,
                ..unit.base
            };
            assert_eq!(derivative.base, expected, "{} per second", unit.name);
            assert_eq!(per_second(*unit), *derivative);
            let written = match unit.name {
                "1" => "1/s".to_string(),
                "C" => "A".to_string(),
                "J" => "W".to_string(),
                "degC" => "K/s".to_string(),
                name if name.ends_with("/s") => format!("{name}2"),
                name => format!("{name}/s"),
            };
            assert_eq!(derivative.name, written);
        }
    }
}
