# luxpose-server built from this repository on Debian 12 (what scripts/setup expects).
FROM debian:12
COPY . /src
WORKDIR /src
RUN scripts/setup && BUILD_TYPE=Release BUILD_DIR=/src/build scripts/build
EXPOSE 50051 9464
ENTRYPOINT ["/src/build/server/luxpose-server"]
