# kubectl apply -k deploy/k8s     (render only: kubectl kustomize deploy/k8s)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: uavcr
labels:
  - pairs:
      app.kubernetes.io/part-of: uavcr
resources:
  - namespace.yaml
  - pvc.yaml
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
configMapGenerator:
  - name: uavcr-server-config
    envs:
      - server.env
images:
  # Point at the registry the image was pushed to: kustomize edit set image uavcr-server=...
  - name: uavcr-server
    newName: uavcr-server
    newTag: latest
