/// A length unit used by a file on disk. Inside nuno everything is metres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LengthUnit {
    /// Metres (glTF, GarmentCode bodies).
    #[default]
    Metre,
    /// Decimetres (MakeHuman OBJ files).
    Decimetre,
    /// Centimetres (iClone BVH).
    Centimetre,
    /// Millimetres (FreeSewing patterns).
    Millimetre,
}

impl LengthUnit {
    /// How many metres one unit is.
    pub fn metres_per_unit(self) -> f32 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Decimetre => 0.1,
            LengthUnit::Centimetre => 0.01,
            LengthUnit::Millimetre => 0.001,
        }
    }

    /// Parses `m`, `dm`, `cm` or `mm`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "m" => Some(LengthUnit::Metre),
            "dm" => Some(LengthUnit::Decimetre),
            "cm" => Some(LengthUnit::Centimetre),
            "mm" => Some(LengthUnit::Millimetre),
            _ => None,
        }
    }
}
