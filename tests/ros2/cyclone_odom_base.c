/* A ROS 2 base, through Cyclone DDS: subscribes geometry_msgs/msg/Twist on
 * rt/cmd_vel, integrates it (unicycle, 500 Hz; zero when no Twist came for
 * 0.5 s, as bases do) and publishes nav_msgs/msg/Odometry on rt/odom at
 * ODOM_HZ (reliable, keep last 10, as ROS 2 drivers commonly do). Each time
 * the base comes to rest after moving it prints "rest T_MS X Y YAW".
 * Usage: cyclone_odom_base DOMAIN SECONDS ODOM_HZ. Exits 0, 1 on a DDS error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "ros2_types.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}
static long long wall_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS ODOM_HZ\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]), odom_hz = atof(argv[3]);
  dds_entity_t p = dds_create_participant(domain, NULL, NULL);
  if (p < 0) { fprintf(stderr, "cyclone: participant: %s\n", dds_strretcode(-p)); return 1; }
  dds_entity_t tt = dds_create_topic(p, &geometry_msgs_msg_dds__Twist__desc, "rt/cmd_vel", NULL, NULL);
  dds_entity_t to = dds_create_topic(p, &nav_msgs_msg_dds__Odometry__desc, "rt/odom", NULL, NULL);
  if (tt < 0 || to < 0) { fprintf(stderr, "cyclone: topic: %s\n", dds_strretcode(-(tt < 0 ? tt : to))); return 1; }
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_entity_t r = dds_create_reader(p, tt, q, NULL);
  dds_entity_t w = dds_create_writer(p, to, q, NULL);
  dds_delete_qos(q);
  if (r < 0 || w < 0) { fprintf(stderr, "cyclone: reader/writer: %s\n", dds_strretcode(-(r < 0 ? r : w))); return 1; }
  printf("ready\n");
  fflush(stdout);
  double x = 0, y = 0, yaw = 0, v = 0, wz = 0, last_twist = -1e9;
  const double start = now_s(), end = start + seconds;
  double t_prev = start, next_odom = start;
  int moving = 0;
  unsigned long twists = 0, odoms = 0;
  void* samples[16] = {0};
  dds_sample_info_t infos[16];
  nav_msgs_msg_dds__Odometry_ o;
  memset(&o, 0, sizeof o);
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  while (now_s() < end) {
    const int n = dds_take(r, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const geometry_msgs_msg_dds__Twist_* m = samples[i];
      v = m->linear.x;
      wz = m->angular.z;
      last_twist = now_s();
      ++twists;
    }
    if (n > 0) dds_return_loan(r, samples, n);
    const double t = now_s(), dt = t - t_prev;
    t_prev = t;
    if (t - last_twist > 0.5) v = wz = 0;
    yaw += wz * dt;
    x += v * dt * cos(yaw);
    y += v * dt * sin(yaw);
    const int now_moving = v != 0 || wz != 0;
    if (moving && !now_moving) {
      printf("rest %lld %.5f %.5f %.5f\n", wall_ms(), x, y, atan2(sin(yaw), cos(yaw)));
      fflush(stdout);
    }
    moving = now_moving;
    if (t >= next_odom) {
      next_odom += 1.0 / odom_hz;
      o.header.stamp.sec = (int32_t)(wall_ms() / 1000);
      o.header.stamp.nanosec = (uint32_t)((wall_ms() % 1000) * 1000000);
      o.pose.pose.position.x = x;
      o.pose.pose.position.y = y;
      o.pose.pose.orientation.z = sin(yaw / 2);
      o.pose.pose.orientation.w = cos(yaw / 2);
      o.twist.twist.linear.x = v;
      o.twist.twist.angular.z = wz;
      if (dds_write(w, &o) == DDS_RETCODE_OK) ++odoms;
    }
    dds_sleepfor(DDS_MSECS(2));
  }
  fprintf(stderr, "base: %lu twists in, %lu odometry out\n", twists, odoms);
  dds_delete(p);
  return 0;
}
