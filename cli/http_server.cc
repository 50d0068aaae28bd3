// The web views' HTTP/1.1 server (http_server.h).
#include "http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <map>
#include <vector>

#include "commands.h"

namespace s2g::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

constexpr std::size_t kMaxRequestBytes = 16u << 20;
constexpr std::size_t kMaxClients = 64;

const char* Reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 413:
      return "Payload Too Large";
    default:
      return "Internal Server Error";
  }
}

void SendAll(int fd, const std::string& data) {
  for (std::size_t sent = 0; sent < data.size();) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the client went away
    sent += static_cast<std::size_t>(n);
  }
}

void Respond(int fd, const HttpResponse& r) {
  SendAll(fd, "HTTP/1.1 " + std::to_string(r.status) + " " + Reason(r.status) +
                  "\r\nContent-Type: " + r.content_type +
                  "\r\nContent-Length: " + std::to_string(r.body.size()) +
                  "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n" + r.body);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The request in `buffer` once it is complete (headers and Content-Length bytes of body).
bool ParseRequest(const std::string& buffer, HttpRequest& request, bool& bad) {
  const std::size_t end = buffer.find("\r\n\r\n");
  if (end == std::string::npos) return false;
  const std::size_t line_end = buffer.find("\r\n");
  const std::string line = buffer.substr(0, line_end);
  const std::size_t s1 = line.find(' '), s2 = line.find(' ', s1 + 1);
  if (s1 == std::string::npos || s2 == std::string::npos) return bad = true;
  request.method = line.substr(0, s1);
  request.path = line.substr(s1 + 1, s2 - s1 - 1);
  request.path = request.path.substr(0, request.path.find('?'));
  std::size_t length = 0;
  for (std::size_t p = line_end + 2; p < end;) {
    const std::size_t e = buffer.find("\r\n", p);
    const std::string header = buffer.substr(p, e - p);
    const std::size_t colon = header.find(':');
    if (colon != std::string::npos && Lower(header.substr(0, colon)) == "content-length") {
      try {
        length = std::stoul(header.substr(colon + 1));
      } catch (const std::exception&) {
        return bad = true;
      }
    }
    p = e + 2;
  }
  if (length > kMaxRequestBytes) return bad = true;
  if (buffer.size() < end + 4 + length) return false;
  request.body = buffer.substr(end + 4, length);
  return true;
}

}  // namespace

void ServeHttp(int port, const std::function<void(int)>& on_listen,
               const std::function<HttpResponse(const HttpRequest&)>& handle,
               const std::function<bool()>& stop) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listener < 0) throw Failure(std::string("cannot open a socket: ") + std::strerror(errno), 1);
  const int one = 1;
  ::setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (port < 0 || port > 65535 ||
      ::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listener, 16) != 0) {
    const std::string why = port < 0 || port > 65535 ? "not a port number" : std::strerror(errno);
    ::close(listener);
    throw Failure("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
  struct sigaction sa {};
  sa.sa_handler = OnSignal;  // no SA_RESTART: poll returns on the signal
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  g_stop = 0;
  on_listen(ntohs(addr.sin_port));

  // Open connections and what each has sent so far; browsers open spare connections that may never
  // send, so all are polled and a request is answered as soon as it is complete.
  std::map<int, std::string> clients;
  while (!g_stop) {
    std::vector<pollfd> fds{{listener, POLLIN, 0}};
    for (const auto& c : clients) fds.push_back({c.first, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), 500) < 0) continue;  // EINTR: the loop checks g_stop
    if (fds[0].revents & POLLIN) {
      const int fd = ::accept(listener, nullptr, nullptr);
      if (fd >= 0 && clients.size() >= kMaxClients)
        ::close(clients.begin()->first), clients.erase(clients.begin());
      if (fd >= 0) clients[fd];
    }
    for (std::size_t k = 1; k < fds.size() && !g_stop; ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const int fd = fds[k].fd;
      char chunk[65536];
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) {
        ::close(fd), clients.erase(fd);
        continue;
      }
      std::string& buffer = clients[fd];
      buffer.append(chunk, static_cast<std::size_t>(n));
      HttpRequest request;
      bool bad = false;
      if (!ParseRequest(buffer, request, bad) && !bad) {
        if (buffer.size() <= kMaxRequestBytes + 65536) continue;
        bad = true;
      }
      Respond(fd, bad ? HttpResponse{400, "text/plain; charset=utf-8", "bad request\n"}
                      : handle(request));
      ::close(fd), clients.erase(fd);
      if (!bad && stop()) g_stop = 1;
    }
  }
  for (const auto& c : clients) ::close(c.first);
  ::close(listener);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
}

}  // namespace s2g::cli
