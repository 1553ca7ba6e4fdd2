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
}
