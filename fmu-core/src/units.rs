//! SI units used by the models, with their base-unit exponents and display units.

use crate::declaration::{BaseUnit, DisplayUnit, Unit};

const fn base(kg: i8, m: i8, s: i8, rad: i8) -> BaseUnit {
    BaseUnit {
        kg,
        m,
        s,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad,
    }
}

const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

pub const DIMENSIONLESS: Unit = Unit {
    name: "1",
    base: base(0, 0, 0, 0),
    display_units: &[],
};
pub const SECOND: Unit = Unit {
    name: "s",
    base: base(0, 0, 1, 0),
    display_units: &[],
};
pub const PER_SECOND: Unit = Unit {
    name: "1/s",
    base: base(0, 0, -1, 0),
    display_units: &[],
};
pub const KILOGRAM: Unit = Unit {
    name: "kg",
    base: base(1, 0, 0, 0),
    display_units: &[],
};
pub const METRE: Unit = Unit {
    name: "m",
    base: base(0, 1, 0, 0),
    display_units: &[],
};
pub const METRE_PER_SECOND: Unit = Unit {
    name: "m/s",
    base: base(0, 1, -1, 0),
    display_units: &[],
};
pub const METRE_PER_SECOND2: Unit = Unit {
    name: "m/s2",
    base: base(0, 1, -2, 0),
    display_units: &[],
};
pub const RADIAN: Unit = Unit {
    name: "rad",
    base: base(0, 0, 0, 1),
    display_units: &[DisplayUnit {
        name: "deg",
        factor: DEG_PER_RAD,
        offset: 0.0,
    }],
};
pub const RADIAN_PER_SECOND: Unit = Unit {
    name: "rad/s",
    base: base(0, 0, -1, 1),
    display_units: &[DisplayUnit {
        name: "deg/s",
        factor: DEG_PER_RAD,
        offset: 0.0,
    }],
};
pub const RADIAN_PER_SECOND2: Unit = Unit {
    name: "rad/s2",
    base: base(0, 0, -2, 1),
    display_units: &[DisplayUnit {
        name: "deg/s2",
        factor: DEG_PER_RAD,
        offset: 0.0,
    }],
};
pub const NEWTON: Unit = Unit {
    name: "N",
    base: base(1, 1, -2, 0),
    display_units: &[],
};
pub const NEWTON_METRE: Unit = Unit {
    name: "N.m",
    base: base(1, 2, -2, 0),
    display_units: &[],
};
pub const JOULE: Unit = Unit {
    name: "J",
    base: base(1, 2, -2, 0),
    display_units: &[],
};
pub const WATT: Unit = Unit {
    name: "W",
    base: base(1, 2, -3, 0),
    display_units: &[],
};
pub const KILOGRAM_METRE2: Unit = Unit {
    name: "kg.m2",
    base: base(1, 2, 0, 0),
    display_units: &[],
};

// Gains of the controllers: what a unit of error asks of an actuator.
pub const NEWTON_PER_METRE: Unit = Unit {
    name: "N/m",
    base: base(1, 0, -2, 0),
    display_units: &[],
};
pub const NEWTON_SECOND_PER_METRE: Unit = Unit {
    name: "N.s/m",
    base: base(1, 0, -1, 0),
    display_units: &[],
};
pub const NEWTON_PER_RADIAN: Unit = Unit {
    name: "N/rad",
    base: base(1, 1, -2, -1),
    display_units: &[],
};
pub const NEWTON_SECOND_PER_RADIAN: Unit = Unit {
    name: "N.s/rad",
    base: base(1, 1, -1, -1),
    display_units: &[],
};
pub const NEWTON_METRE_PER_RADIAN: Unit = Unit {
    name: "N.m/rad",
    base: base(1, 2, -2, -1),
    display_units: &[],
};
pub const NEWTON_METRE_SECOND_PER_RADIAN: Unit = Unit {
    name: "N.m.s/rad",
    base: base(1, 2, -1, -1),
    display_units: &[],
};
pub const PER_SECOND2: Unit = Unit {
    name: "1/s2",
    base: base(0, 0, -2, 0),
    display_units: &[],
};

/// Each state unit the models use, with the unit of its time derivative.
const PER_SECOND_TABLE: &[(Unit, Unit)] = &[
    (DIMENSIONLESS, PER_SECOND),
    (PER_SECOND, PER_SECOND2),
    (METRE, METRE_PER_SECOND),
    (METRE_PER_SECOND, METRE_PER_SECOND2),
    (RADIAN, RADIAN_PER_SECOND),
    (RADIAN_PER_SECOND, RADIAN_PER_SECOND2),
];

const fn same_name(a: &str, b: &str) -> bool {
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
    fn each_unit_per_second_has_the_base_unit_divided_by_a_second() {
        for (unit, derivative) in PER_SECOND_TABLE {
            let expected = BaseUnit {
                s: unit.base.s - 1,
                ..unit.base
            };
            assert_eq!(derivative.base, expected, "{} per second", unit.name);
            assert_eq!(per_second(*unit), *derivative);
            let written = match unit.name {
                "1" => "1/s".to_string(),
                name if name.ends_with("/s") => format!("{name}2"),
                name => format!("{name}/s"),
            };
            assert_eq!(derivative.name, written);
        }
    }
}
