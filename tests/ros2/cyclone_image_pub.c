/* A ROS 2 camera driver's output, through Cyclone DDS: publishes
 * sensor_msgs/msg/Image on rt/TOPIC, W x H rgb8 with a moving pattern, at
 * RATE Hz for SECONDS, then BAD damaged ones (an unknown encoding, a step
 * that disagrees with the data, a zero size), one of each in turn.
 * Usage: cyclone_image_pub DOMAIN TOPIC SECONDS RATE W H BAD
 * Prints "published GOOD good BAD bad". Exits 0, 1 on a DDS error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "ros2_types.h"

int main(int argc, char** argv) {
  if (argc != 8) {
    fprintf(stderr, "usage: %s DOMAIN TOPIC SECONDS RATE W H BAD\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char topic_name[256];
  snprintf(topic_name, sizeof topic_name, "rt/%s", argv[2]);
  const double seconds = atof(argv[3]), rate = atof(argv[4]);
  const unsigned w = (unsigned)atoi(argv[5]), h = (unsigned)atoi(argv[6]);
  const int bad = atoi(argv[7]);
  dds_entity_t p = dds_create_participant(domain, NULL, NULL);
  if (p < 0) { fprintf(stderr, "cyclone: participant: %s\n", dds_strretcode(-p)); return 1; }
  dds_entity_t t = dds_create_topic(p, &sensor_msgs_msg_dds__Image__desc, topic_name, NULL, NULL);
  if (t < 0) { fprintf(stderr, "cyclone: topic: %s\n", dds_strretcode(-t)); return 1; }
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t wr = dds_create_writer(p, t, q, NULL);
  dds_delete_qos(q);
  if (wr < 0) { fprintf(stderr, "cyclone: writer: %s\n", dds_strretcode(-wr)); return 1; }
  /* Wait for the bridge to match (up to 10 s). */
  for (int i = 0; i < 1000; ++i) {
    dds_publication_matched_status_t st;
    dds_get_publication_matched_status(wr, &st);
    if (st.current_count > 0) break;
    dds_sleepfor(DDS_MSECS(10));
  }
  unsigned char* buf = malloc((size_t)w * h * 3);
  sensor_msgs_msg_dds__Image_ m;
  memset(&m, 0, sizeof m);
  m.header.frame_id = "camera";
  const int frames = (int)(seconds * rate);
  int good = 0, sent_bad = 0;
  for (int f = 0; f < frames + bad; ++f) {
    for (unsigned y = 0; y < h; ++y)
      for (unsigned x = 0; x < w; ++x) {
        unsigned char* px = buf + ((size_t)y * w + x) * 3;
        px[0] = (unsigned char)((x + (unsigned)f * 7) * 255 / w);
        px[1] = (unsigned char)(y * 255 / h);
        px[2] = (unsigned char)(((x / 16 + y / 16) % 2) * 200);
      }
    m.height = h;
    m.width = w;
    m.encoding = "rgb8";
    m.step = w * 3;
    m.data._buffer = buf;
    m.data._length = m.data._maximum = w * h * 3;
    m.data._release = false;
    /* The capture time, as a camera driver stamps it (the percept carries it on). */
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    m.header.stamp.sec = (int32_t)ts.tv_sec;
    m.header.stamp.nanosec = (uint32_t)ts.tv_nsec;
    if (f >= frames) {
      switch ((f - frames) % 3) {
        case 0: m.encoding = "bayer_rggb8"; break;
        case 1: m.step = w * 3 + 1; break; /* step * height no longer matches the data */
        case 2: m.width = 0; m.step = 0; m.data._length = 0; break;
      }
      ++sent_bad;
    } else {
      ++good;
    }
    dds_return_t rc = dds_write(wr, &m);
    if (rc < 0) fprintf(stderr, "cyclone: write: %s\n", dds_strretcode(-rc));
    dds_sleepfor((dds_duration_t)(1e9 / rate));
  }
  printf("published %d good %d bad\n", good, sent_bad);
  dds_sleepfor(DDS_MSECS(500));
  free(buf);
  dds_delete(p);
  return 0;
}
