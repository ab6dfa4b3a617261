# luxpose-server on Debian 12, in two stages: the build (scripts/setup installs what the
# build needs), then a slim runtime with only the libraries the binaries link (Debian's
# runtime packages), running as an unprivileged user.
#   docker build -f deploy/Dockerfile -t luxpose .
FROM debian:12 AS build
COPY . /src
WORKDIR /src
RUN scripts/setup \
 && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
 && cmake --build build -j 2 --target luxpose-server luxposectl

FROM debian:12-slim
# The packages of the libraries luxpose-server and luxposectl link (objdump NEEDED).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libabsl20220623 libfmt9 libgrpc++1.51 libgrpc29 libprotobuf32 libspdlog1.10 \
      libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 \
      libopencv-calib3d406 libopencv-contrib406 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
      libsqlite3-0 libpq5 libssl3 ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/luxpose --create-home luxpose
COPY --from=build /src/build/server/luxpose-server /src/build/client/luxposectl /usr/local/bin/
USER 10001
WORKDIR /var/lib/luxpose
EXPOSE 50051 9464
ENTRYPOINT ["/usr/local/bin/luxpose-server"]
# One server on its own SQLite file, open: give --tokens and a postgresql:// --db for a
# fleet (deploy/k8s does).
CMD ["--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9464", \
     "--db", "/var/lib/luxpose/luxpose.db", "--insecure"]
