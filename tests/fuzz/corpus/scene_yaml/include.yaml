include: [other.yaml, cloud.pcd]
name: inc
