// Demo components for the foundation's demo graph: a managed talker and a
// managed listener on std_msgs/Header.
//
// demo/Talker   publishes ~ "chatter" (std_msgs/Header, frame_id "hello N")
//               at parameter rate_hz (default 10) while active.
// demo/Listener subscribes "chatter"; counts and logs what it hears while active.
// Parameters are read on configure; a set is refused while active (LifecycleNode's rule).
#pragma once

namespace ironflight::demo {
// Adds "demo/Talker" and "demo/Listener" to the framework's ComponentRegistry.
void registerComponents();
}  // namespace ironflight::demo
