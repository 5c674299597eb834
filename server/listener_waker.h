// Fast stop for civetweb servers (prometheus-cpp's Exposer, the HTTP gateway).
//
// civetweb's accept loop polls its listening socket with a 2 s timeout and
// checks the stop flag only between polls, so stopping a civetweb server
// alone takes up to 2 s. RunWhileWakingListener runs `stop` while another
// thread connects to `address` every few milliseconds to wake that poll; the
// stop then takes milliseconds. Loopback only: `address` must be one of
// ikd's own listeners ("host:port"; 0.0.0.0 and :: are reached via
// loopback).
#ifndef IK_SERVER_LISTENER_WAKER_H_
#define IK_SERVER_LISTENER_WAKER_H_

#include <functional>
#include <string>

namespace ik::server {

void RunWhileWakingListener(const std::string& address,
                            const std::function<void()>& stop);

}  // namespace ik::server

#endif  // IK_SERVER_LISTENER_WAKER_H_
