//! Generates the protobuf message types from the RCRS server's own schema, with protox as the
//! compiler so that no `protoc` is needed.

fn main() {
    println!("cargo:rerun-if-changed=proto/RCRSProto.proto");
    let descriptors = match protox::compile(["RCRSProto.proto"], ["proto"]) {
        Ok(d) => d,
        Err(e) => panic!("proto/RCRSProto.proto does not compile: {e}"),
    };
    let mut config = prost_build::Config::new();
    // Ordered maps: a message encodes to the same bytes every time, so records and digests of
    // a run are reproducible.
    config.btree_map(["."]);
    if let Err(e) = config.compile_fds(descriptors) {
        panic!("cannot generate the protobuf types: {e}");
    }
}
