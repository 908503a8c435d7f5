# The eom command in a small image, for deploy/kubernetes/*.yaml:
#   docker build -f deploy/kubernetes/Dockerfile -t registry.example.org/eom:0.1.0 .
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --bin eom

FROM debian:bookworm-slim
COPY --from=build /src/target/release/eom /usr/local/bin/eom
ENTRYPOINT ["eom"]
