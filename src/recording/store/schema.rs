//! The protobuf messages of the scalar channels (package `skater`) and the schema data that
//! lets other readers decode them; positions use the Foxglove schemas.

#[derive(Clone, PartialEq, prost::Message)]
pub struct Lean {
    #[prost(double, tag = "1")]
    pub roll_deg: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct SkateForce {
    #[prost(double, tag = "1")]
    pub f_n: f64,
    #[prost(double, tag = "2")]
    pub f_lat: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct Scalar {
    #[prost(double, tag = "1")]
    pub value: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct Event {
    #[prost(string, tag = "1")]
    pub kind: String,
    #[prost(string, tag = "2")]
    pub side: String,
    #[prost(double, tag = "3")]
    pub t1: f64,
    #[prost(string, tag = "4")]
    pub label: String,
}

/// The `FileDescriptorSet` describing the messages above: the protobuf schema data.
pub fn descriptor_set() -> Vec<u8> {
    use prost::Message as _;
    use prost_types::field_descriptor_proto::{Label, Type};
    use prost_types::{
        DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
    };
    let message = |name: &str, fields: &[(&str, Type)]| DescriptorProto {
        name: Some(name.into()),
        field: fields
            .iter()
            .enumerate()
            .map(|(k, (field, ty))| FieldDescriptorProto {
                name: Some((*field).into()),
                number: Some(k as i32 + 1),
                label: Some(Label::Optional as i32),
                r#type: Some(*ty as i32),
                json_name: Some((*field).into()),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    };
    let file = FileDescriptorProto {
        name: Some("skater.proto".into()),
        package: Some("skater".into()),
        message_type: vec![
            message("Lean", &[("roll_deg", Type::Double)]),
            message(
                "SkateForce",
                &[("f_n", Type::Double), ("f_lat", Type::Double)],
            ),
            message("Scalar", &[("value", Type::Double)]),
            message(
                "Event",
                &[
                    ("kind", Type::String),
                    ("side", Type::String),
                    ("t1", Type::Double),
                    ("label", Type::String),
                ],
            ),
        ],
        syntax: Some("proto3".into()),
        ..Default::default()
    };
    FileDescriptorSet { file: vec![file] }.encode_to_vec()
}
