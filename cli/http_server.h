#pragma once
// A small HTTP/1.1 server on POSIX sockets for the local web views of the s2g program: 127.0.0.1
// only, one request handled at a time, every response closes its connection.
#include <functional>
#include <string>

namespace s2g::cli {

struct HttpRequest {
  std::string method, path, body;  ///< path without the query string
};
struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

/// Listens on 127.0.0.1:port (0: a free port), calls `on_listen` with the bound port, then answers
/// requests with `handle` until SIGINT or SIGTERM arrives or `stop()` is true after a request.
/// Throws Failure (exit 2) when the port cannot be bound.
void ServeHttp(int port, const std::function<void(int)>& on_listen,
               const std::function<HttpResponse(const HttpRequest&)>& handle,
               const std::function<bool()>& stop);

}  // namespace s2g::cli
