# Foresight on a ROS 2 Jazzy apt install (for users with Docker; not used by CI here).
#   docker build -f docker/Dockerfile -t foresight .
#   docker run --rm -it foresight ros2 run foresight_ros executive
FROM ros:jazzy

# Python dependencies that are not ROS packages (pip, pinned like requirements.txt).
RUN apt-get update && apt-get install -y --no-install-recommends python3-pip python3-numpy python3-yaml \
    && rm -rf /var/lib/apt/lists/*
RUN pip3 install --break-system-packages --no-cache-dir \
    pybullet==3.2.7 mcap==1.6.0 mcap-ros2-support==0.6.0 foxglove-sdk==0.30.3

WORKDIR /ws
COPY packages/ src/
COPY colcon.meta .
# packages/tf2_msgs stands in for the tf2_msgs wheel the pip environment lacks; here the real
# ros-jazzy-tf2-msgs is used (rosdep installs it for foresight_ros), so the copy goes.
RUN rm -rf src/tf2_msgs && . /opt/ros/jazzy/setup.sh \
    && apt-get update \
    && rosdep install --from-paths src --ignore-src -y \
    && rm -rf /var/lib/apt/lists/* \
    && colcon build --metas colcon.meta

# Loopback-only DDS by default (every socket on 127.0.0.1, see config/fastdds_loopback.xml); for
# multi-host projection workers: -e FASTRTPS_DEFAULT_PROFILES_FILE= -e ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET.
ENV FASTRTPS_DEFAULT_PROFILES_FILE=/ws/install/foresight_ros/share/foresight_ros/config/fastdds_loopback.xml
RUN echo 'source /ws/install/setup.bash' >> /root/.bashrc
SHELL ["/bin/bash", "-c"]
ENTRYPOINT ["/bin/bash", "-c", "source /ws/install/setup.bash && exec \"$@\"", "--"]
CMD ["bash"]
