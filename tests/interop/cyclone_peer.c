/* cyclone_peer: a foreign-vendor (Eclipse Cyclone DDS, C API) peer for the
 * interop test. It speaks ROS 2 on the wire without any ROS or ironflight
 * code: DDS topics rt/..., type std_msgs::msg::dds_::Header_.
 *
 *   cyclone_peer --domain N [--timeout-s S]
 *
 * - subscribes to rt/interop/to_cyclone and prints every sample as
 *     received sec=<s> nanosec=<ns> frame_id=<text> encapsulation=<hex>
 *   (encapsulation: the first two payload bytes as sent, 0001 = XCDR1 LE)
 * - publishes on rt/interop/from_cyclone every 100 ms
 *     stamp {sec 4242, nanosec 999000111}, frame_id "hello_from_cyclone"
 *   and, once a sample has arrived, also its echo:
 *     stamp {sec + 1, nanosec}, frame_id "echo:" + frame_id
 * - prints the data representations its writer offers and its reader
 *   accepts (Cyclone's defaults for this final type are left untouched), as
 *     writer_data_representation=XCDR1 reader_data_representation=XCDR1,XCDR2
 * - exits 0 two seconds after the first received sample (time for the echo
 *   to be delivered), 2 when nothing arrived within the timeout, 1 on error.
 *
 * Network settings come from CYCLONEDDS_URI (set by the test: loopback,
 * unicast only, participant index auto).
 */
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "InteropHeader.h"

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int sig) {
  (void)sig;
  stop_requested = 1;
}

static const char* repr_name(dds_data_representation_id_t r) {
  switch (r) {
    case DDS_DATA_REPRESENTATION_XCDR1: return "XCDR1";
    case DDS_DATA_REPRESENTATION_XCDR2: return "XCDR2";
    default: return "OTHER";
  }
}

static void print_repr(const char* what, dds_entity_t e) {
  dds_qos_t* q = dds_create_qos();
  uint32_t n = 0;
  dds_data_representation_id_t* values = NULL;
  printf("%s=", what);
  if (dds_get_qos(e, q) == DDS_RETCODE_OK && dds_qget_data_representation(q, &n, &values)) {
    for (uint32_t i = 0; i < n; ++i) printf("%s%s", i ? "," : "", repr_name(values[i]));
    dds_free(values);
  } else {
    printf("unset");
  }
  dds_delete_qos(q);
}

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_peer: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

int main(int argc, char** argv) {
  long domain = -1;
  double timeout_s = 30.0;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
      domain = strtol(argv[++i], NULL, 10);
    } else if (strcmp(argv[i], "--timeout-s") == 0 && i + 1 < argc) {
      timeout_s = strtod(argv[++i], NULL);
    } else {
      fprintf(stderr, "usage: cyclone_peer --domain N [--timeout-s S]\n");
      return 1;
    }
  }
  if (domain < 0 || domain > 232) {
    fprintf(stderr, "cyclone_peer: --domain 0..232 is required\n");
    return 1;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  setvbuf(stdout, NULL, _IOLBF, 0);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) return fail("create participant", participant);

  /* rmw's default QoS for topics: reliable, volatile, keep last 10. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);

  const dds_entity_t to_topic =
      dds_create_topic(participant, &std_msgs_msg_dds__Header__desc, "rt/interop/to_cyclone", NULL, NULL);
  if (to_topic < 0) return fail("create topic rt/interop/to_cyclone", to_topic);
  const dds_entity_t from_topic =
      dds_create_topic(participant, &std_msgs_msg_dds__Header__desc, "rt/interop/from_cyclone", NULL, NULL);
  if (from_topic < 0) return fail("create topic rt/interop/from_cyclone", from_topic);
  const dds_entity_t reader = dds_create_reader(participant, to_topic, qos, NULL);
  if (reader < 0) return fail("create reader", reader);
  const dds_entity_t writer = dds_create_writer(participant, from_topic, qos, NULL);
  if (writer < 0) return fail("create writer", writer);
  dds_delete_qos(qos);

  print_repr("writer_data_representation", writer);
  printf(" ");
  print_repr("reader_data_representation", reader);
  printf("\nready\n");

  const dds_time_t start = dds_time();
  const dds_time_t deadline = start + (dds_time_t)(timeout_s * 1e9);
  dds_time_t first_received = 0;
  int have_echo = 0;
  std_msgs_msg_dds__Header_ echo;
  char echo_text[512];
  memset(&echo, 0, sizeof echo);
  echo.frame_id = echo_text;

  while (!stop_requested) {
    const dds_time_t now = dds_time();
    if (first_received && now - first_received > DDS_SECS(2)) break;
    if (!first_received && now > deadline) break;

    /* Take the serialized form, to report the encapsulation the writer used
     * (first two bytes of the payload: 0x0001 CDR_LE = XCDR1, 0x0007 = XCDR2 LE),
     * then decode it. */
    struct ddsi_serdata* serdata = NULL;
    dds_sample_info_t info;
    dds_return_t n;
    while ((n = dds_takecdr(reader, &serdata, 1, &info, DDS_ANY_STATE)) > 0) {
      if (info.valid_data) {
        unsigned char encap[4] = {0, 0, 0, 0};
        if (ddsi_serdata_size(serdata) >= 4) ddsi_serdata_to_ser(serdata, 0, 4, encap);
        std_msgs_msg_dds__Header_ h;
        memset(&h, 0, sizeof h);
        if (!ddsi_serdata_to_sample(serdata, &h, NULL, NULL)) {
          fprintf(stderr, "cyclone_peer: could not decode a sample\n");
        } else {
          printf("received sec=%d nanosec=%u frame_id=%s encapsulation=%02x%02x\n", (int)h.stamp.sec,
                 (unsigned)h.stamp.nanosec, h.frame_id ? h.frame_id : "", encap[0], encap[1]);
          echo.stamp.sec = h.stamp.sec + 1;
          echo.stamp.nanosec = h.stamp.nanosec;
          snprintf(echo_text, sizeof echo_text, "echo:%s", h.frame_id ? h.frame_id : "");
          have_echo = 1;
          if (!first_received) first_received = now;
          dds_sample_free(&h, &std_msgs_msg_dds__Header__desc, DDS_FREE_CONTENTS);
        }
      }
      ddsi_serdata_unref(serdata);
      serdata = NULL;
    }
    if (n < 0) return fail("take", n);

    std_msgs_msg_dds__Header_ hello;
    hello.stamp.sec = 4242;
    hello.stamp.nanosec = 999000111u;
    hello.frame_id = "hello_from_cyclone";
    dds_return_t rc = dds_write(writer, &hello);
    if (rc != DDS_RETCODE_OK) return fail("write", rc);
    if (have_echo) {
      rc = dds_write(writer, &echo);
      if (rc != DDS_RETCODE_OK) return fail("write echo", rc);
    }
    dds_sleepfor(DDS_MSECS(100));
  }
  dds_delete(participant);
  if (!first_received) {
    printf("nothing received\n");
    return 2;
  }
  printf("done\n");
  return 0;
}
