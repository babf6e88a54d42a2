/* A ROS 2 base's view of engram-ros2-bridge, through Cyclone DDS: subscribes
 * geometry_msgs/msg/Twist on rt/TOPIC (reliable, volatile, keep last 100)
 * and prints one line per sample: "twist T_MS LX LY LZ AX AY AZ".
 * Usage: cyclone_twist_sub DOMAIN TOPIC SECONDS. Exits 0, 1 on a DDS error. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dds/dds.h"
#include "ros2_types.h"

static long long now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN TOPIC SECONDS\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char topic_name[256];
  snprintf(topic_name, sizeof topic_name, "rt/%s", argv[2]);
  const double seconds = atof(argv[3]);
  dds_entity_t p = dds_create_participant(domain, NULL, NULL);
  if (p < 0) { fprintf(stderr, "cyclone: participant: %s\n", dds_strretcode(-p)); return 1; }
  dds_entity_t t = dds_create_topic(p, &geometry_msgs_msg_dds__Twist__desc, topic_name, NULL, NULL);
  if (t < 0) { fprintf(stderr, "cyclone: topic: %s\n", dds_strretcode(-t)); return 1; }
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 100);
  dds_entity_t r = dds_create_reader(p, t, q, NULL);
  dds_delete_qos(q);
  if (r < 0) { fprintf(stderr, "cyclone: reader: %s\n", dds_strretcode(-r)); return 1; }
  printf("ready\n");
  fflush(stdout);
  const long long end = now_ms() + (long long)(seconds * 1000);
  void* samples[16] = {0};
  dds_sample_info_t infos[16];
  while (now_ms() < end) {
    const int n = dds_take(r, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const geometry_msgs_msg_dds__Twist_* m = samples[i];
      printf("twist %lld %.6f %.6f %.6f %.6f %.6f %.6f\n", now_ms(), m->linear.x, m->linear.y, m->linear.z, m->angular.x,
             m->angular.y, m->angular.z);
    }
    if (n > 0) dds_return_loan(r, samples, n);
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(2));
  }
  dds_delete(p);
  return 0;
}
